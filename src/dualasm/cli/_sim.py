"""``dualasm verify`` and ``dualasm probe``: a plan replayed in physics, thresholds derived by
tilting each step's part out of its seat."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import DualasmError
from ._common import add_replay_flags, open_task, replay_config
from ._flags import add_config_flags, config_from_args, positive

#: ``dualasm verify``'s exit status when no part left its seat but some seat was not judged.
UNJUDGED = 3


def add_parsers(sub, wanted) -> None:
    p = sub.add_parser(
        "verify",
        help="replay a plan in physics (MuJoCo): does every placed part stay on its seat?",
        description="Replays a bundle in MuJoCo: every part a free body of its convex pieces with its mass, "
        "on the table; a closed hand holds its part by a weld to a handle that follows the plan's "
        "tool-centre point continuously (interpolated at every physics step); a released part is free. "
        "Reports, per placed part, its worst drift from its seat relative to the base (centre of mass [mm], "
        "tilt of its removal axis [deg]), when and where it first left the tolerance, its errors after "
        "settling, and ASAP's stability score (displacement after settling at most 2 mm). The parts' "
        "convex pieces are fitted to their mates at the assembled pose (split along the mates' surfaces, "
        "0.05 mm off them); seats whose pieces still overlap a mate are kept on their seat and reported as "
        "unverifiable. Writes DIR/verify.json; exit status 1 when a part leaves its seat, "
        f"{UNJUDGED} when none does but some seat was not judged.",
    )
    p.add_argument("bundle", metavar="DIR", help="a folder written by `dualasm plan`")
    p.add_argument("--video", metavar="FILE", help="also write FILE.mp4 or FILE.gif of the simulated replay")
    p.add_argument("--fps", type=positive, default=15.0, help="video frames per second (default: 15)")
    p.add_argument(
        "--speed", type=positive, default=4.0, help="video time per plan time (default: 4, faster)"
    )
    add_replay_flags(p)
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
        "--write",
        action="store_true",
        help="write the suggested thresholds into the task file (a file, not a built-in task)",
    )
    from ..sim import ProbeConfig

    add_config_flags(p, ProbeConfig, "probe (MuJoCo)")
    p.set_defaults(func=_cmd_probe)


def _video_path(args: argparse.Namespace) -> Path | None:
    if args.video is None:
        return None
    from ..extras import require

    video = Path(args.video)
    if video.suffix not in (".mp4", ".gif"):
        raise DualasmError(f"--video {args.video}: expected a .mp4 or .gif file name")
    if not video.parent.is_dir():
        raise DualasmError(f"--video {args.video}: the folder {video.parent} does not exist")
    require("imageio", "--video")
    return video


def _cmd_verify(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.progress import Progress

    from ..plan import read_bundle
    from ..sim import describe
    from ..workflows import verify_plan, write_verdict

    config = replay_config(args)
    video = _video_path(args)
    plan = read_bundle(args.bundle)
    with Progress(console=Console(stderr=True), transient=True) as progress:
        bar = progress.add_task("simulating", total=1.0)
        report, frames = verify_plan(
            plan,
            config,
            frame_every_s=args.speed / args.fps if video else None,
            progress=lambda done: progress.update(bar, completed=done),
        )
    console = Console()
    console.print(_seats_table(report, args.bundle, config))
    for s in report.seats:
        if s.status == "unverifiable":
            console.print(
                f"[yellow]{s.part}[/]: unverifiable: the convex pieces of it and a mate still overlap by "
                f"{s.overlap_mm:.1f} mm at the assembled pose once fitted to each other (more than "
                "--overlap-mm); kept on its seat, not judged (finer pieces: a smaller decompose_threshold "
                "for its parts in the task)"
            )
    if report.first_failure is not None:
        console.print(f"[red]{describe(report.first_failure)}[/]")
    out = write_verdict(report, args.bundle)
    if video is not None:
        from ..viz import render_replay

        with Console(stderr=True).status(f"rendering {video.name}"):
            n = render_replay(plan, [(f.t, f.parts) for f in frames], video, fps=args.fps)
        console.print(f"wrote {video}: {n} images")
    colour = {"passed": "green", "failed": "red"}.get(report.verdict, "yellow")
    console.print(f"[{colour}]{report.summary()}[/]; {out}")
    return {"passed": 0, "failed": 1}.get(report.verdict, UNJUDGED)


def _seats_table(report, bundle: str, config):
    from rich.table import Table

    physics = config.physics
    table = Table(
        "part",
        "step",
        "seat",
        "worst [mm]",
        "worst [deg]",
        "left its seat",
        "after settling [mm, deg]",
        "ASAP",
        title=f"{bundle}: {report.task} seed {report.seed}, friction {physics.friction:g}, "
        f"tolerance {physics.tolerance_mm:g} mm / {physics.tolerance_deg:g} deg",
    )
    for s in report.seats:
        status = {"seated": "[green]seated[/]", "left": "[red]left[/]"}.get(
            s.status, "[yellow]unverifiable[/]"
        )
        left = f"{s.left.segment} at {s.left.t:.2f} s" if s.left else "-"
        asap = "-" if s.status == "unverifiable" else ("stable" if s.asap_stable else "[red]unstable[/]")
        worst = (f"{s.worst_mm:.1f}", f"{s.worst_deg:.1f}")
        table.add_row(s.part, str(s.step), status, *worst, left, f"{s.final_mm:.1f}, {s.final_deg:.1f}", asap)
    return table


def _cmd_probe(args: argparse.Namespace) -> int:
    from rich.console import Console

    from ..sim import ProbeConfig, probe_task

    config = config_from_args(args, ProbeConfig)
    task = open_task(args)
    if args.write and (task.source is None or not Path(args.task).is_file()):
        raise DualasmError(
            f"--write: {args.task} is a built-in task; expected a task file (copy its .toml beside its "
            "meshes, then probe the copy)"
        )
    with Console(stderr=True).status(f"probing {task.name}") as status:
        results = probe_task(
            task, config, progress=lambda text: status.update(f"probing {task.name}: {text}")
        )
    console = Console()
    console.print(_probe_table(task, results, config))
    console.print(
        "angles between the removal direction and gravity: 180 = gravity straight into the seat; a part "
        "stays while the angle is above its threshold"
    )
    if args.write:
        _write_thresholds(args.task, results, config, console)
    return 0


def _probe_table(task, results, config):
    from rich.table import Table

    p = config.physics
    table = Table(
        "step",
        "part",
        "left its seat at [deg]",
        "suggested threshold [deg]",
        "task's threshold [deg]",
        "",
        title=f"{task.name}: friction {p.friction:g}, tolerance {p.tolerance_mm:g} mm / "
        f"{p.tolerance_deg:g} deg, margin {config.margin_deg:g} deg",
    )
    for r in results:
        verdict = ""
        if r.suggested_deg is not None:
            verdict = "[red]too low[/]" if r.threshold_deg < r.suggested_deg else "safe"
        left = "-" if r.left_at_deg is None else f"{r.left_at_deg:.1f}"
        suggested = "-" if r.suggested_deg is None else f"{r.suggested_deg:.1f}"
        table.add_row(str(r.step), r.part, left, suggested, f"{r.threshold_deg:.1f}", verdict or r.note)
    return table


def _write_thresholds(path: str, results, config, console) -> None:
    from ..task import write_step_thresholds

    friction = config.physics.friction
    derived = {
        r.part: (
            r.suggested_deg,
            f"dualasm probe: left its seat at {r.left_at_deg:.1f} deg (friction {friction:g})",
        )
        for r in results
        if r.suggested_deg is not None and r.left_at_deg is not None
    }
    if derived:
        write_step_thresholds(path, derived)
    console.print(f"wrote {len(derived)} step thresholds into {path}")
