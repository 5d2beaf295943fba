"""The ``dualasm`` command."""

from __future__ import annotations

import argparse
import logging
import sys
from collections.abc import Sequence

import numpy as np

from .errors import DualasmError


def _cmd_tasks(args: argparse.Namespace) -> int:
    from rich.console import Console

    from .task import builtin_tasks, load_task

    console = Console()
    for name in sorted(builtin_tasks()):
        task = load_task(name)
        console.print(
            f"[bold]{name:<8}[/] {len(task.parts)} parts, {len(task.steps)} steps: {task.description}"
        )
    return 0


def _cmd_show(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.table import Table

    from .task import load_task

    task = load_task(args.task)
    console = Console()
    console.print(f"[bold]{task.name}[/]: {task.description}  (robot {task.robot}, file {task.source})")
    parts = Table(
        "part",
        "from",
        "mass [kg]",
        "size [mm]",
        "volume [cm³]",
        "pieces",
        "start xyz [m]",
        title="parts (start poses in the table frame)",
    )
    for p in task.parts:
        size = "×".join(f"{v * 1e3:.0f}" for v in p.part.extents)
        xyz = " ".join(f"{v:.3f}" for v in p.T_table_start[:3, 3])
        parts.add_row(
            p.name,
            p.builder or p.mesh_file.name,
            f"{p.part.mass:.3f}",
            size,
            f"{p.part.volume * 1e6:.1f}",
            str(len(p.part.pieces)),
            xyz,
        )
    console.print(parts)
    steps = Table(
        "step", "adds", "onto", "removal (asm frame)", "insert [m]", "threshold [deg]", title="steps"
    )
    for s in task.steps:
        before = [p.name for p in task.parts[: [q.name for q in task.parts].index(s.part)]]
        removal = np.array2string(s.removal, precision=3, suppress_small=True)
        steps.add_row(
            str(s.index),
            s.part,
            ", ".join(before),
            removal,
            f"{s.insert_distance:.3f}",
            f"{s.threshold_deg:.1f}",
        )
    console.print(steps)
    console.print("[green]task file is valid[/]")
    return 0


GRASP_FLAGS = (
    ("spacing", float, "distance between contact points on a facet [m]"),
    ("max_per_facet", int, "at most this many contact points per facet"),
    ("edge_margin", float, "contacts stay this far inside their facets [m]"),
    ("approaches", int, "approach directions about each closing axis"),
    ("normal_tol_deg", float, "contact normals anti-parallel within this [deg]"),
    ("max_com_distance", float, "grasp centre at most this far from the centre of mass [m]"),
)


def add_grasp_flags(p: argparse.ArgumentParser) -> None:
    from .grasps import GraspConfig

    defaults = GraspConfig()
    for name, kind, text in GRASP_FLAGS:
        p.add_argument(
            f"--{name.replace('_', '-')}",
            type=kind,
            default=getattr(defaults, name),
            help=f"{text} (default: {getattr(defaults, name)})",
        )


def grasp_config(args: argparse.Namespace):
    from .grasps import GraspConfig

    return GraspConfig(**{name: getattr(args, name) for name, _, _ in GRASP_FLAGS})


def _cmd_grasps(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.table import Table

    from .errors import DualasmError
    from .robot import Robot
    from .space import GASpace
    from .task import load_task

    task = load_task(args.task)
    robot = Robot.load(task.robot)
    names = [p.name for p in task.parts]
    if args.part is not None and args.part not in names:
        from .errors import did_you_mean

        raise DualasmError(
            f"--part {args.part!r} is not a part of {task.name}; {did_you_mean(args.part, names)}"
        )
    ga = GASpace.build(task, robot.arm("left").gripper, grasp_config(args), use_cache=not args.no_cache)
    table = Table(
        "part",
        "grasps",
        "facet pairs",
        "free at start",
        "placements",
        "synthesis [s]",
        title=f"grasps of {task.name}" + (" (from the cache)" if ga.from_cache else ""),
    )
    shown = [args.part] if args.part else names
    for name in shown:
        g = ga.grasps[name]
        free = ga.free_at_start(name, robot.config.table.height)
        table.add_row(
            name,
            str(len(g)),
            str(g.facet_pairs),
            str(int(free.sum())),
            str(len(ga.placements[name])),
            f"{ga.synthesis_s[name]:.2f}",
        )
    Console().print(table)
    if args.out:
        write_grasps(args.out, {n: ga.grasps[n] for n in shown})
        Console().print(f"wrote {args.out}")
    return 0


def write_grasps(path: str, grasps: dict) -> None:
    """Grasps per part as JSON (readable) or NPZ (arrays), by the file's suffix."""
    import json
    from pathlib import Path

    from .errors import DualasmError

    out = Path(path)
    if out.suffix == ".npz":
        np.savez_compressed(
            out,
            **{
                f"{n}/{k}": getattr(g, k)
                for n, g in grasps.items()
                for k in ("T_part_tcp", "width", "contacts", "facets")
            },
        )
    elif out.suffix == ".json":
        out.write_text(
            json.dumps(
                {
                    n: {
                        "T_part_tcp": g.T_part_tcp.tolist(),
                        "width": g.width.tolist(),
                        "contacts": g.contacts.tolist(),
                    }
                    for n, g in grasps.items()
                }
            )
        )
    else:
        raise DualasmError(f"--out {path}: expected a .json or .npz file name")


def _cmd_bench(args: argparse.Namespace) -> int:
    from .bench import run_bench

    return run_bench(args)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="dualasm",
        description="Dual-arm robotic assembly planning that respects gravity. "
        "Units: metres, radians (degrees only where an option says _deg), kilograms, seconds.",
    )
    parser.add_argument("-v", "--verbose", action="count", default=0, help="more log output (-vv for debug)")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("tasks", help="list the built-in tasks, one line each")
    p.set_defaults(func=_cmd_tasks)

    p = sub.add_parser(
        "show",
        help="validate a task and show its parts and steps",
        description="Load and validate a task file (or a built-in task by name); "
        "print every part (mass [kg], size [mm], start pose [m]) and every step "
        "(removal direction, insertion length [m], gravity threshold [deg]).",
    )
    p.add_argument(
        "task",
        metavar="TASK_OR_FILE",
        help="built-in task name (see `dualasm tasks`) or path to a task .toml",
    )
    p.set_defaults(func=_cmd_show)

    p = sub.add_parser(
        "grasps",
        help="synthesise the grasps of a task's parts",
        description="Grasps on planar facets for every part (or one): counts, facet pairs, "
        "how many the table and the other parts leave free at the start poses, and the stable "
        "placements. Cached on disk (~/.cache/dualasm or $DUALASM_CACHE).",
    )
    p.add_argument("task", metavar="TASK_OR_FILE", help="built-in task name or path to a task .toml")
    p.add_argument("--part", help="only this part")
    p.add_argument("--out", metavar="FILE", help="write the grasps (part frame) to FILE.json or FILE.npz")
    p.add_argument("--no-cache", action="store_true", help="synthesise again and do not write the cache")
    add_grasp_flags(p)
    p.set_defaults(func=_cmd_grasps)

    from .bench import add_bench_parser

    add_bench_parser(sub, _cmd_bench)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    level = [logging.WARNING, logging.INFO, logging.DEBUG][min(args.verbose, 2)]
    logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s")
    try:
        return args.func(args)
    except DualasmError as exc:
        print(f"dualasm: error: {exc}", file=sys.stderr)  # noqa: T201
        return 2


if __name__ == "__main__":
    sys.exit(main())
