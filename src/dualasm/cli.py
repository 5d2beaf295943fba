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
