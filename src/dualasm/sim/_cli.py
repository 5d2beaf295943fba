"""The ``dualasm verify`` and ``dualasm probe`` commands, and the physics flags ``plan --verify``
shares with them."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from .._flags import positive, whole
from ..errors import DualasmError
from ._settings import (
    AZIMUTHS,
    FRICTION,
    MARGIN_DEG,
    OVERLAP_M,
    RATE_DEG_S,
    SETTLE_S,
    TIMESTEP,
    TOLERANCE_DEG,
    TOLERANCE_M,
)


def add_physics_flags(p: argparse.ArgumentParser, *, settle: bool = True) -> None:
    """Friction, tolerances and the physics step (``settle``: and the settling time)."""
    g = p.add_argument_group("physics (MuJoCo)")
    g.add_argument(
        "--friction",
        type=positive,
        default=FRICTION,
        metavar="MU",
        help=f"Coulomb friction between parts and with the table (default: {FRICTION})",
    )
    g.add_argument(
        "--tolerance-mm",
        type=positive,
        default=TOLERANCE_M * 1e3,
        metavar="MM",
        help="a part has left its seat when its centre of mass is this far from it, relative to the base "
        f"[mm] (default: {TOLERANCE_M * 1e3:g})",
    )
    g.add_argument(
        "--tolerance-deg",
        type=positive,
        default=TOLERANCE_DEG,
        metavar="DEG",
        help="... or when its removal axis has tilted this far from the seat's [deg] "
        f"(default: {TOLERANCE_DEG:g})",
    )
    g.add_argument(
        "--timestep",
        type=positive,
        default=TIMESTEP,
        metavar="S",
        help=f"physics step [s] (default: {TIMESTEP})",
    )
    if settle:
        g.add_argument(
            "--settle",
            type=float,
            default=SETTLE_S,
            metavar="S",
            help=f"time held still after the last waypoint before the final poses are read [s] "
            f"(default: {SETTLE_S:g})",
        )
        g.add_argument(
            "--overlap-mm",
            type=positive,
            default=OVERLAP_M * 1e3,
            metavar="MM",
            help="mates' convex pieces reaching deeper than this into each other at the assembled pose make "
            "the seat unverifiable: kept on its seat, not judged [mm] (default: "
            f"{OVERLAP_M * 1e3:g})",
        )


def replay_settings(args: argparse.Namespace) -> dict:
    """The keyword arguments of :func:`dualasm.sim.replay` from :func:`add_physics_flags`'s flags."""
    if args.settle < 0:
        raise DualasmError(f"--settle {args.settle}: expected seconds >= 0")
    return {
        "friction": args.friction,
        "tolerance_m": args.tolerance_mm / 1e3,
        "tolerance_deg": args.tolerance_deg,
        "settle_s": args.settle,
        "timestep": args.timestep,
        "overlap_m": args.overlap_mm / 1e3,
    }


def add_sim_parsers(sub) -> None:
    p = sub.add_parser(
        "verify",
        help="replay a plan in physics (MuJoCo): does every placed part stay on its seat?",
        description="Replays a bundle in MuJoCo: every part a free body of its convex pieces with its mass, "
        "on the table; a closed hand holds its part by a weld to a handle that follows the plan's "
        "tool-centre point continuously (interpolated at every physics step); a released part is free. "
        "Reports, per placed part, its worst drift from its seat relative to the base (centre of mass [mm], "
        "tilt of its removal axis [deg]), when and where it first left the tolerance, its errors after "
        "settling, and ASAP's stability score (displacement after settling at most 2 mm). Seats whose "
        "mates' convex pieces overlap at the assembled pose are kept on their seat and reported as "
        "unverifiable. Writes DIR/verify.json; exit status 1 when a part leaves its seat.",
    )
    p.add_argument("bundle", metavar="DIR", help="a folder written by `dualasm plan`")
    p.add_argument("--video", metavar="FILE", help="also write FILE.mp4 or FILE.gif of the simulated replay")
    p.add_argument("--fps", type=positive, default=15.0, help="video frames per second (default: 15)")
    p.add_argument(
        "--speed", type=positive, default=4.0, help="video time per plan time (default: 4, faster)"
    )
    add_physics_flags(p)
    p.set_defaults(func=_cmd_verify)

    p = sub.add_parser(
        "probe",
        help="derive gravity thresholds: tilt each step's part out of its seat in physics",
        description="For each step, its part is seated on the parts before it (held still) and gravity is "
        "turned slowly from straight into the seat about an axis across the part's removal direction "
        "(--axes of them, evenly spaced), until the part leaves its seat. Reports the angle between the "
        "removal direction and gravity at which it left (the worst over the axes), the threshold that "
        "suggests (that angle plus --margin-deg) and the task's own; --write puts the suggested "
        "thresholds into the task file (comments and layout kept).",
    )
    p.add_argument("task", metavar="TASK_OR_FILE", help="built-in task name or path to a task .toml")
    p.add_argument(
        "--rate",
        type=positive,
        default=RATE_DEG_S,
        metavar="DEG_S",
        help=f"how fast gravity turns [deg/s] (default: {RATE_DEG_S:g}: slow enough to be quasi-static)",
    )
    p.add_argument(
        "--axes",
        type=whole(1, 36),
        default=AZIMUTHS,
        metavar="N",
        help=f"tilting axes across the removal direction, one run each (default: {AZIMUTHS})",
    )
    p.add_argument(
        "--margin-deg",
        type=float,
        default=MARGIN_DEG,
        metavar="DEG",
        help=f"suggested threshold = the angle at which the part left + this [deg] (default: {MARGIN_DEG:g})",
    )
    p.add_argument(
        "--write",
        action="store_true",
        help="write the suggested thresholds into the task file (a file, not a built-in task)",
    )
    add_physics_flags(p, settle=False)
    p.set_defaults(func=_cmd_probe)


def _cmd_verify(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.progress import Progress
    from rich.table import Table

    from ..files import write_text_atomically
    from ..plan import read_bundle
    from ._replay import describe, replay

    settings = replay_settings(args)
    video = None
    if args.video is not None:
        video = Path(args.video)
        if video.suffix not in (".mp4", ".gif"):
            raise DualasmError(f"--video {args.video}: expected a .mp4 or .gif file name")
        if not video.parent.is_dir():
            raise DualasmError(f"--video {args.video}: the folder {video.parent} does not exist")
        try:
            import imageio  # noqa: F401
        except ImportError:
            raise DualasmError("--video needs imageio: pip install 'dualasm[viz]'") from None
    bundle = read_bundle(args.bundle)
    if bundle.status != "solved" or not bundle.segments:
        raise DualasmError(
            f"{args.bundle}: the plan is {bundle.status} ({bundle.reason or 'no motion'}): nothing to replay"
        )
    with Progress(console=Console(stderr=True), transient=True) as progress:
        bar = progress.add_task("simulating", total=1.0)
        report, frames = replay(
            bundle,
            **settings,
            frame_every_s=args.speed / args.fps if video else None,
            progress=lambda done: progress.update(bar, completed=done),
        )
    console = Console()
    table = Table(
        "part",
        "step",
        "seat",
        "worst [mm]",
        "worst [deg]",
        "left its seat",
        "after settling [mm, deg]",
        "ASAP",
        title=f"{args.bundle}: {report.task} seed {report.seed}, friction {args.friction:g}, "
        f"tolerance {args.tolerance_mm:g} mm / {args.tolerance_deg:g} deg",
    )
    for s in report.seats:
        status = {"seated": "[green]seated[/]", "left": "[red]left[/]"}.get(
            s.status, "[yellow]unverifiable[/]"
        )
        left = f"{s.left.segment} at {s.left.t:.2f} s" if s.left else "-"
        asap = "-" if s.status == "unverifiable" else ("stable" if s.asap_stable else "[red]unstable[/]")
        table.add_row(
            s.part,
            str(s.step),
            status,
            f"{s.worst_mm:.1f}",
            f"{s.worst_deg:.1f}",
            left,
            f"{s.final_mm:.1f}, {s.final_deg:.1f}",
            asap,
        )
    console.print(table)
    for s in report.seats:
        if s.status == "unverifiable":
            console.print(
                f"[yellow]{s.part}[/]: unverifiable: the convex pieces of it and a mate overlap by "
                f"{s.overlap_mm:.1f} mm at the assembled pose (more than --overlap-mm); kept on its seat, "
                "not judged (finer pieces: a smaller decompose_threshold for its parts in the task)"
            )
    if report.first_failure is not None:
        console.print(f"[red]{describe(report.first_failure)}[/]")
    out = Path(args.bundle) / "verify.json"
    write_text_atomically(out, json.dumps(report.to_json(), indent=1, allow_nan=False))
    if video is not None:
        from ..viz import render_replay

        with Console(stderr=True).status(f"rendering {video.name}"):
            n = render_replay(bundle, [(f.t, f.parts) for f in frames], video, fps=args.fps)
        console.print(f"wrote {video}: {n} images")
    colour = {"passed": "green", "failed": "red"}.get(report.verdict, "yellow")
    console.print(f"[{colour}]{report.summary()}[/]; {out}")
    return 0 if report.passed else 1


def _cmd_probe(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.table import Table

    from ..task import load_task, write_step_thresholds
    from ._probe import probe_task

    task = load_task(args.task)
    if args.write and (task.source is None or not Path(args.task).is_file()):
        raise DualasmError(
            f"--write: {args.task} is a built-in task; expected a task file (copy its .toml beside its "
            "meshes, then probe the copy)"
        )
    with Console(stderr=True).status(f"probing {task.name}") as status:
        results = probe_task(
            task,
            friction=args.friction,
            tolerance_m=args.tolerance_mm / 1e3,
            tolerance_deg=args.tolerance_deg,
            rate_deg_s=args.rate,
            azimuths=args.axes,
            margin_deg=args.margin_deg,
            timestep=args.timestep,
            progress=lambda text: status.update(f"probing {task.name}: {text}"),
        )
    console = Console()
    table = Table(
        "step",
        "part",
        "left its seat at [deg]",
        "suggested threshold [deg]",
        "task's threshold [deg]",
        "",
        title=f"{task.name}: friction {args.friction:g}, tolerance {args.tolerance_mm:g} mm / "
        f"{args.tolerance_deg:g} deg, margin {args.margin_deg:g} deg",
    )
    for r in results:
        verdict = ""
        if r.suggested_deg is not None:
            verdict = "[red]too low[/]" if r.threshold_deg < r.suggested_deg else "safe"
        table.add_row(
            str(r.step),
            r.part,
            "-" if r.left_at_deg is None else f"{r.left_at_deg:.1f}",
            "-" if r.suggested_deg is None else f"{r.suggested_deg:.1f}",
            f"{r.threshold_deg:.1f}",
            verdict or r.note,
        )
    console.print(table)
    console.print(
        "angles between the removal direction and gravity: 180 = gravity straight into the seat; a part "
        "stays while the angle is above its threshold"
    )
    if args.write:
        derived = {
            r.part: (
                r.suggested_deg,
                f"dualasm probe: left its seat at {r.left_at_deg:.1f} deg (friction {args.friction:g})",
            )
            for r in results
            if r.suggested_deg is not None and r.left_at_deg is not None
        }
        if derived:
            write_step_thresholds(args.task, derived)
        console.print(f"wrote {len(derived)} step thresholds into {args.task}")
    return 0
