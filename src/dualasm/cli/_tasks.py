"""``dualasm tasks``, ``show`` and ``grasps``: the built-in tasks, one task validated and shown,
and its parts' grasps."""

from __future__ import annotations

import argparse
import json

import numpy as np

from ..errors import DualasmError, did_you_mean
from ._common import check_out_file, open_task
from ._flags import add_config_flags, config_from_args


def add_parsers(sub, wanted) -> None:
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
        description="Grasps on planar facets for every part (or one), and antipodal ones on curved faces "
        "where the facets give few: counts, facet pairs, antipodal grasps, "
        "how many the table and the other parts leave free at the start poses, and the stable "
        "placements. Cached on disk (~/.cache/dualasm or $DUALASM_CACHE).",
    )
    p.add_argument("task", metavar="TASK_OR_FILE", help="built-in task name or path to a task .toml")
    p.add_argument("--part", help="only this part")
    p.add_argument("--out", metavar="FILE", help="write the grasps (part frame) to FILE.json or FILE.npz")
    p.add_argument("--no-cache", action="store_true", help="synthesise again and do not write the cache")
    if wanted("grasps"):  # the generated flags import the grasps module
        from ..grasps import GraspConfig

        add_config_flags(p, GraspConfig, "grasps")
    p.set_defaults(func=_cmd_grasps)


def _cmd_tasks(args: argparse.Namespace) -> int:
    from rich.console import Console

    from ..files import builtin_task_files, read_toml

    console = Console()
    files = builtin_task_files()
    width = max(len(n) for n in files)
    for name in sorted(files):  # read, not loaded: `dualasm show NAME` validates one
        data = read_toml(files[name])
        parts, steps = len(data.get("parts", [])), len(data.get("steps", []))
        console.print(f"[bold]{name:<{width}}[/] {parts} parts, {steps} steps: {data.get('description', '')}")
    return 0


def _cmd_show(args: argparse.Namespace) -> int:
    from rich.console import Console

    from ..planner import check_clear_of_robot
    from ..robot import Robot
    from ..space import GASpace
    from ..task import check_on_table

    task = open_task(args)
    robot = Robot.load(task.robot)  # an unknown or broken robot is an error here too
    check_on_table(task, robot.config.table.center, robot.config.table.size, robot.config.name)
    check_clear_of_robot(task, robot)
    console = Console()
    console.print(f"[bold]{task.name}[/]: {task.description}  (robot {task.robot}, file {task.source})")
    with Console(stderr=True).status("grasps of every part (cached for planning)"):
        grasps = GASpace.build(task, robot.arm("left").gripper).grasps
    console.print(_parts_table(task, grasps))
    for name, g in grasps.items():
        for line in grasp_warnings(name, len(g), 1, 1, 1):  # only "no grasp at all": the rest is `grasps`'
            console.print(f"[yellow]{line}[/]")
    console.print(_steps_table(task))
    if task.cones:
        console.print(
            "gravity: every free direction of each loose placed part, worked out from the meshes "
            "when planning (\\[gravity] cones); the removal directions set the insertions"
        )
    unseated = _unseatable(task)
    for line in unseated:
        console.print(f"[yellow]gravity: {line}[/]")
    if task.space:
        given = ", ".join(f"{k} {v}" for k, v in task.space.items())
        console.print(f"assembly space: {given} (the task's [space]; a plan flag given wins)")
    if unseated:
        console.print("[yellow]task file is valid, but it cannot plan as it is (gravity, above)[/]")
        return 1
    console.print("[green]task file is valid[/]")
    return 0


def _unseatable(task) -> list[str]:
    """Why gravity cannot keep some step's loose parts seated, one line a step."""
    from rich.console import Console

    from ..precedence import unseatable, with_free_cones

    if task.cones:
        with Console(stderr=True).status("free cones of the placed parts (blocking graph, cached)"):
            return unseatable(with_free_cones(task))
    return unseatable(task)


def _parts_table(task, grasps):
    from rich.table import Table

    table = Table(
        "part",
        "from",
        "mass [kg]",
        "size [mm]",
        "volume [cm³]",
        "pieces",
        "grasps",
        "start xyz [m]",
        title="parts (start poses in the table frame)",
    )
    for p in task.parts:
        size = "×".join(f"{v * 1e3:.0f}" for v in p.part.extents)
        xyz = " ".join(f"{v:.3f}" for v in p.T_table_start[:3, 3])
        source = p.builder or (p.mesh_file.name if p.mesh_file else "")
        volume = f"{p.part.volume * 1e6:.1f}"
        table.add_row(
            p.name,
            source,
            f"{p.part.mass:.3f}",
            size,
            volume,
            str(len(p.part.pieces)),
            str(len(grasps[p.name])),
            xyz,
        )
    return table


def _steps_table(task):
    from rich.table import Table

    table = Table(
        "step", "adds", "onto", "removal (asm frame)", "insert [m]", "threshold [deg]", title="steps"
    )
    names = [p.name for p in task.parts]
    for s in task.steps:
        removal = np.array2string(s.removal, precision=3, suppress_small=True)
        if s.inferred:
            removal += " (from the meshes)"
        onto = ", ".join(names[: names.index(s.part)])
        table.add_row(
            str(s.index), s.part, onto, removal, f"{s.insert_distance:.3f}", f"{s.threshold_deg:.1f}"
        )
    return table


def _cmd_grasps(args: argparse.Namespace) -> int:
    from rich.console import Console

    from ..grasps import GraspConfig
    from ..robot import Robot
    from ..space import GASpace

    if args.out:
        check_out_file(args.out, (".npz", ".json"))  # before any work
    task = open_task(args)
    robot = Robot.load(task.robot)
    names = [p.name for p in task.parts]
    if args.part is not None and args.part not in names:
        raise DualasmError(
            f"--part {args.part!r} is not a part of {task.name}; {did_you_mean(args.part, names)}"
        )
    config = config_from_args(args, GraspConfig)
    ga = GASpace.build(task, robot.arm("left").gripper, config, use_cache=not args.no_cache)
    shown = [args.part] if args.part else names
    table, warnings = _grasps_table(task, robot, ga, shown)
    console = Console()
    console.print(table)
    for line in warnings:
        console.print(f"[yellow]{line}[/]")
    if args.out:
        write_grasps(args.out, {n: ga.grasps[n] for n in shown})
        console.print(f"wrote {args.out}")
    return 0


def _grasps_table(task, robot, ga, shown: list[str]):
    from rich.table import Table

    table = Table(
        "part",
        "grasps",
        "facet pairs",
        "antipodal",
        "free at start",
        "free in assembly",
        "both",
        "placements",
        "synthesis [s]",
        title=f"grasps of {task.name}" + (" (from the cache)" if ga.from_cache else ""),
    )
    warnings = []
    for name in shown:
        g = ga.grasps[name]
        free = ga.free_at_start(name, robot.config.table.height)
        useful = ga.free_in_assembly(name, task.assembled_with(name))
        counts = (int(free.sum()), int(useful.sum()), int((free & useful).sum()))
        table.add_row(
            name,
            str(len(g)),
            str(g.facet_pairs),
            str(g.antipodal),
            *map(str, counts),
            str(len(ga.placements[name])),
            f"{ga.synthesis_s[name]:.2f}",
        )
        warnings += grasp_warnings(name, len(g), *counts)
    return table, warnings


def grasp_warnings(name: str, total: int, at_start: int, in_assembly: int, both: int) -> list[str]:
    """What a part's grasp counts mean for planning, one line each (none when all is well)."""
    if total == 0:
        return [
            f"{name}: no grasp: no pair of parallel flat faces wide enough inside their edges, and no "
            "antipodal pair of contacts on its curved faces that the jaws span (smaller --edge-margin or "
            "--spacing, a wider --cone-deg, or more --antipodal-points find more on thin or curved parts)"
        ]
    out = []
    if in_assembly == 0:
        out.append(f"{name}: none of its {total} grasps is clear of the other parts in the assembly")
    elif both == 0:
        out.append(
            f"{name}: none of the {in_assembly} grasps that work in the assembly can be taken at its start "
            "pose (the planner then tries a regrasp through its stable placements)"
        )
    elif at_start == 0:
        out.append(f"{name}: none of its {total} grasps can be taken at its start pose")
    return out


def write_grasps(path: str, grasps: dict) -> None:
    """Grasps per part as JSON (readable) or NPZ (arrays), by the file's suffix."""
    out = check_out_file(path, (".npz", ".json"))
    try:
        if out.suffix == ".npz":
            keys = ("T_part_tcp", "width", "contacts", "facets")
            np.savez_compressed(out, **{f"{n}/{k}": getattr(g, k) for n, g in grasps.items() for k in keys})
        else:
            keys = ("T_part_tcp", "width", "contacts")
            out.write_text(
                json.dumps({n: {k: getattr(g, k).tolist() for k in keys} for n, g in grasps.items()})
            )
    except OSError as exc:
        raise DualasmError(f"--out {path}: could not write ({exc.strerror or exc})") from None
