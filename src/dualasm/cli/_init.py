"""``dualasm init``: a task from CAD meshes in assembled pose."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import DualasmError
from ._common import check_out_file, messages, stop_if_interrupted
from ._flags import positive, whole


def add_parsers(sub, wanted) -> None:
    p = sub.add_parser(
        "init",
        help="a task from CAD: meshes in assembled pose -> removal directions, order, start poses",
        description="Reads one mesh per part in its assembled pose (a folder or files; STL, OBJ or PLY), "
        "mends open seams, finds the contacts and the directional blocking graph (each part swept along "
        "every candidate direction past every other, touching allowed), an order in which every part goes "
        "on by a straight move, each part's removal direction (the free axis of the meshes' frame, else the "
        "middle of its free cone) and start poses "
        "on stable placements on the table (the base's placements tried by planning, --trials); writes "
        "TASK.toml and its meshes (TASK_meshes/, binary PLY in metres, each recentred on its box), and "
        "checks that the task loads. Exit status 1 when the task it wrote does not plan (gravity "
        "cannot keep some step's loose parts seated, or no base placement tried planned). With --check, "
        "only the checks that need the meshes alone, in seconds, and nothing written.",
    )
    p.add_argument("meshes", nargs="+", metavar="MESHES", help="a folder of meshes, or mesh files")
    p.add_argument("--out", metavar="TASK.toml", help="the task file to write (required unless --check)")
    p.add_argument(
        "--check",
        action="store_true",
        help="report what init would refuse or flag (units, mending, interference, an order, a stable "
        "base, gravity) without decomposing, measuring reach or planning; writes nothing. Exit status 0: "
        "init would go on to plan; 1: it would write a task that cannot plan; 2: it would refuse",
    )
    p.add_argument(
        "--units", choices=("mm", "cm", "m"), help="the meshes' unit (default: guessed from the size)"
    )
    p.add_argument("--name", help="the task's name (default: the file's stem)")
    p.add_argument("--description", help="one line on what the product is (default: its parts' names)")
    p.add_argument("--robot", default="nextage", help="built-in robot or robot config (default: nextage)")
    _add_inference_flags(p)
    p.add_argument("--force", action="store_true", help="replace TASK.toml and its meshes")
    p.set_defaults(func=_cmd_init)


def _add_inference_flags(p) -> None:
    """How the task is inferred: thresholds, directions, the base and its placements tried."""
    p.add_argument(
        "--threshold-deg",
        type=positive,
        default=None,
        metavar="DEG",
        help="gravity threshold of every step [deg], kept from every free direction of each loose part "
        "(default: 90, and for a part free both ways along an axis, which no orientation keeps at 90, "
        "where friction 0.5 lets it slide, 63.4, + 5)",
    )
    p.add_argument(
        "--directions",
        default="icosphere2",
        choices=("icosphere1", "icosphere2", "icosphere3"),
        help="candidate directions besides ±axes and contact normals (default: icosphere2, 162)",
    )
    p.add_argument(
        "--trials",
        type=whole(0),
        default=4,
        metavar="N",
        help="plan (seed 0) with up to N start placements of the base, the most promising first, and keep "
        "the first that plans (default: 4; 0: keep the most promising unplanned)",
    )
    p.add_argument(
        "--base",
        metavar="PART",
        help="the part the others go onto (its name, e.g. part3, or its file's stem; default: the part "
        "with the most contacts, then the largest)",
    )


def _cmd_init(args: argparse.Namespace) -> int:
    from rich.console import Console

    if args.check:
        return _check(args)
    if args.out is None:
        raise DualasmError("init: --out TASK.toml is required (or --check, which writes nothing)")
    out = check_out_file(args.out, (".toml",), new=not args.force)
    meshes = out.with_name(f"{out.stem}_meshes")
    if meshes.exists() and not args.force:
        raise DualasmError(f"{meshes}: exists; the meshes of {out.name} go there (--force replaces them)")
    options = _options(args)
    inferred = infer(args.meshes, out, options, messages())
    names, order = inferred.names, inferred.order
    Console().print(
        f"wrote {out} and {meshes}/: order {' -> '.join(names[i] for i in order.parts)} "
        f"(the base: {names[order.base]}); `dualasm show {out}` lists it"
    )
    if inferred.unseatable:
        Console().print("[yellow]it cannot plan as it is: gravity cannot keep every loose part seated[/]")
        return 1
    if inferred.planned is False:
        Console().print("[yellow]no base placement tried planned (seed 0): see above, and the file[/]")
        return 1
    return 0


def _check(args: argparse.Namespace) -> int:
    """``init --check``: what init would refuse or flag, nothing written."""
    import time

    from rich.console import Console

    from ..workflows import check_product

    if args.out is not None:
        raise DualasmError("init --check writes nothing: drop --out (or drop --check to write the task)")
    began = time.perf_counter()
    console = messages()
    with console.status("reading the meshes") as status:
        say, doing = _reporting(console, status)
        checked = check_product(args.meshes, _options(args), say=say, doing=doing)
    names, order = checked.names, checked.order
    took = f"checked in {time.perf_counter() - began:.1f} s"
    sequence = " -> ".join(names[i] for i in order.parts)
    if checked.unseatable:
        Console().print(
            f"[yellow]init would write the task (order {sequence}), but it cannot plan: gravity cannot "
            f"keep every loose part seated (above)[/]; {took}"
        )
        return 1
    Console().print(f"init would go on to plan: order {sequence} (the base: {names[order.base]}); {took}")
    return 0


def _options(args: argparse.Namespace):
    from ..workflows import InferOptions

    return InferOptions(
        units=args.units,
        name=args.name,
        description=args.description,
        robot=args.robot,
        threshold_deg=args.threshold_deg,
        directions=args.directions,
        trials=args.trials,
        base=args.base,
    )


def infer(sources, out: Path, options, console):
    """:func:`dualasm.workflows.infer_task` with its lines printed and its work shown as a status."""
    from ..workflows import infer_task

    with console.status("reading the meshes") as status:
        say, doing = _reporting(console, status)
        return infer_task(sources, out, options, say=say, doing=doing)


def _reporting(console, status):
    """What init says (a line) and is doing (the status), each a point where a Ctrl-C that came
    while a library loaded stops the command."""

    def say(line: str) -> None:
        stop_if_interrupted()
        console.print(line)

    def doing(text: str) -> None:
        stop_if_interrupted()
        status.update(text)

    return say, doing
