"""``dualasm export``, ``render`` and ``view``: a plan for a robot, in pictures, in the browser."""

from __future__ import annotations

import argparse
import threading
from pathlib import Path

from ..errors import DualasmError
from ._common import check_out_file
from ._flags import positive, whole


def add_parsers(sub, wanted) -> None:
    _add_export(sub)
    _add_render(sub)
    p = sub.add_parser(
        "view",
        help="see a plan (or a task) in the browser: robot, parts, timeline, gravity margins",
        description="Serves a page (viser) with the bundle's robot, the table and the parts in their own "
        "colours; a timeline to scrub and play; the step and segment on show; each part seated on a carried "
        "sub-assembly with its removal direction's angle to gravity against its threshold (arrows turn red "
        "within 10 deg of it); on request a part's grasp candidates and the assembly poses that "
        "pass the gravity filter. Given a task instead: the parts at rest and the product assembled.",
    )
    p.add_argument("source", metavar="DIR_OR_TASK", help="a bundle folder, a task file or a built-in task")
    p.add_argument("--host", default="127.0.0.1", help="address to serve on (default: 127.0.0.1)")
    p.add_argument("--port", type=whole(0, 65535), default=8080, help="port (default: 8080; 0: any free one)")
    p.set_defaults(func=_cmd_view)


def _add_export(sub) -> None:
    p = sub.add_parser(
        "export",
        help="write a plan for a robot: ROS 2 JointTrajectory bag (SQLite or MCAP) or CSV",
        description="One trajectory_msgs/JointTrajectory per segment on /dualasm/trajectory (joint names "
        "of the bundle's robot, time from the segment's start [s], positions [rad], velocities [rad/s]) "
        "and the jaw openings [m] as a sensor_msgs/JointState on /dualasm/gripper, in a ROS 2 bag "
        "(ros2-bag: SQLite storage; mcap: MCAP storage), written without ROS; or CSV with one row per "
        "waypoint (t [s], step, segment, kind, every joint, both jaw openings).",
    )
    p.add_argument("bundle", metavar="DIR", help="a folder written by `dualasm plan`")
    p.add_argument(
        "--format", choices=("ros2-bag", "mcap", "csv"), default="ros2-bag", help="(default: ros2-bag)"
    )
    p.add_argument("--out", required=True, metavar="PATH", help="the bag folder or CSV file to write (new)")
    p.set_defaults(func=_cmd_export)


def _add_render(sub) -> None:
    p = sub.add_parser(
        "render",
        help="render a plan headless: key poses as a PNG, or the whole plan as GIF or MP4",
        description="The bundle's robot, table and parts (each in its own colour) rendered with MuJoCo's "
        "offscreen renderer (MUJOCO_GL=egl: the CPU, no display) from a fixed camera in front of the robot. "
        "FILE.png: a contact sheet of each step's assembly pose and the finished product; FILE.gif or "
        "FILE.mp4: the whole plan.",
    )
    p.add_argument("bundle", metavar="DIR", help="a folder written by `dualasm plan`")
    p.add_argument("--out", required=True, metavar="FILE", help="FILE.png, FILE.gif or FILE.mp4")
    size = whole(16, 4096)
    p.add_argument(
        "--width", type=size, default=640, metavar="PX", help="image width [pixels] (default: 640)"
    )
    p.add_argument(
        "--height", type=size, default=480, metavar="PX", help="image height [pixels] (default: 480)"
    )
    p.add_argument("--fps", type=positive, default=15.0, help="video frames per second (default: 15)")
    p.add_argument(
        "--speed", type=positive, default=4.0, help="video time per plan time (default: 4, faster)"
    )
    p.set_defaults(func=_cmd_render)


def _cmd_export(args: argparse.Namespace) -> int:
    from rich.console import Console

    from ..plan import read_bundle

    out = check_out_file(args.out, new=True)
    plan = read_bundle(args.bundle)
    if args.format == "csv":
        from ..export import write_csv

        what = f"{write_csv(plan, out)} waypoints"
    else:
        from ..export import write_ros2_bag

        n = write_ros2_bag(plan, out, storage="mcap" if args.format == "mcap" else "sqlite3")
        what = f"{n} messages ({len(plan.segments)} trajectories and gripper states)"
    Console().print(f"wrote {out}: {what}")
    return 0


def _cmd_render(args: argparse.Namespace) -> int:
    from rich.console import Console

    from ..extras import require
    from ..plan import read_bundle

    out = check_out_file(args.out, (".png", ".gif", ".mp4"))
    require("imageio", "dualasm render")  # before reading anything
    plan = read_bundle(args.bundle)
    from ..viz import render_file

    with Console(stderr=True).status(f"rendering {out.name}"):
        n = render_file(plan, out, width=args.width, height=args.height, fps=args.fps, speed=args.speed)
    Console().print(f"wrote {out}: {n} images of {args.width} x {args.height} pixels")
    return 0


def _cmd_view(args: argparse.Namespace) -> int:
    from rich.console import Console

    from ..extras import require
    from ..plan import is_bundle, read_bundle

    path = Path(args.source)
    if path.is_dir() and not is_bundle(path):
        raise DualasmError(f"{path}: no plan.json here (expected a bundle folder, a task file or a built-in)")
    require("viser", "dualasm view")
    from ..viz import Source, serve

    if path.is_dir():
        source = Source.of_plan(read_bundle(path))
    else:
        from ..robot import Robot
        from ._common import open_task

        task = open_task(argparse.Namespace(task=args.source))
        source = Source.of_task(task, Robot.load(task.robot))
    try:
        server, viewer = serve(source, args.host, args.port)
    except OSError as exc:
        raise DualasmError(f"--host {args.host} --port {args.port}: cannot serve there ({exc})") from None
    host = "localhost" if args.host in ("0.0.0.0", "::") else args.host
    Console().print(f"viewing {source.task.name} at http://{host}:{server.get_port()} (Ctrl-C stops)")
    stop = threading.Event()
    try:
        viewer.play(stop)  # returns when interrupted
    except KeyboardInterrupt:
        pass
    finally:
        stop.set()
        server.stop()
    return 0
