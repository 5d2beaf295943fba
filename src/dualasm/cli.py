"""The ``dualasm`` command."""

from __future__ import annotations

import argparse
import logging
import sys
from collections.abc import Sequence

import numpy as np

from ._flags import add_config_flags, config_from_args, positive, whole
from .errors import DualasmError


def _cmd_tasks(args: argparse.Namespace) -> int:
    from rich.console import Console

    from .files import builtin_task_files, read_toml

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
    from rich.table import Table

    from .robot import Robot
    from .task import check_on_table, load_task

    task = load_task(args.task)
    robot = Robot.load(task.robot)  # an unknown or broken robot is an error here too
    check_on_table(task, robot.config.table.center, robot.config.table.size, robot.config.name)
    from .planner import check_clear_of_robot

    check_clear_of_robot(task, robot)
    console = Console()
    console.print(f"[bold]{task.name}[/]: {task.description}  (robot {task.robot}, file {task.source})")
    from .space import GASpace

    with Console(stderr=True).status("grasps of every part (cached for planning)"):
        grasps = GASpace.build(task, robot.arm("left").gripper).grasps
    parts = Table(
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
        parts.add_row(
            p.name,
            p.builder or (p.mesh_file.name if p.mesh_file else ""),
            f"{p.part.mass:.3f}",
            size,
            f"{p.part.volume * 1e6:.1f}",
            str(len(p.part.pieces)),
            str(len(grasps[p.name])),
            xyz,
        )
    console.print(parts)
    for name, g in grasps.items():
        for line in grasp_warnings(name, len(g), 1, 1, 1):  # only "no grasp at all": the rest is `grasps`'
            console.print(f"[yellow]{line}[/]")
    steps = Table(
        "step", "adds", "onto", "removal (asm frame)", "insert [m]", "threshold [deg]", title="steps"
    )
    for s in task.steps:
        before = [p.name for p in task.parts[: [q.name for q in task.parts].index(s.part)]]
        removal = np.array2string(s.removal, precision=3, suppress_small=True)
        if s.inferred:
            removal += " (from the meshes)"
        steps.add_row(
            str(s.index),
            s.part,
            ", ".join(before),
            removal,
            f"{s.insert_distance:.3f}",
            f"{s.threshold_deg:.1f}",
        )
    console.print(steps)
    if task.cones:
        console.print(
            "gravity: every free direction of each loose placed part, worked out from the meshes "
            "when planning ([gravity] cones); the removal directions set the insertions"
        )
    if task.space:
        given = ", ".join(f"{k} {v}" for k, v in task.space.items())
        console.print(f"assembly space: {given} (the task's [space]; a plan flag given wins)")
    console.print("[green]task file is valid[/]")
    return 0


def grasp_flags(p: argparse.ArgumentParser) -> None:
    from .grasps import GraspConfig

    add_config_flags(p, GraspConfig, "grasps")


def _cmd_grasps(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.table import Table

    from .errors import DualasmError
    from .robot import Robot
    from .space import GASpace
    from .task import load_task

    if args.out:
        check_out_file(args.out, (".npz", ".json"))  # before any work
    task = load_task(args.task)
    robot = Robot.load(task.robot)
    names = [p.name for p in task.parts]
    if args.part is not None and args.part not in names:
        from .errors import did_you_mean

        raise DualasmError(
            f"--part {args.part!r} is not a part of {task.name}; {did_you_mean(args.part, names)}"
        )
    from .grasps import GraspConfig

    config = config_from_args(args, GraspConfig)
    ga = GASpace.build(task, robot.arm("left").gripper, config, use_cache=not args.no_cache)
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
    shown = [args.part] if args.part else names
    warnings = []
    for name in shown:
        g = ga.grasps[name]
        free = ga.free_at_start(name, robot.config.table.height)
        useful = ga.free_in_assembly(name, task.assembled_with(name))
        table.add_row(
            name,
            str(len(g)),
            str(g.facet_pairs),
            str(g.antipodal),
            str(int(free.sum())),
            str(int(useful.sum())),
            str(int((free & useful).sum())),
            str(len(ga.placements[name])),
            f"{ga.synthesis_s[name]:.2f}",
        )
        warnings += grasp_warnings(
            name, len(g), int(free.sum()), int(useful.sum()), int((free & useful).sum())
        )
    console = Console()
    console.print(table)
    for line in warnings:
        console.print(f"[yellow]{line}[/]")
    if args.out:
        write_grasps(args.out, {n: ga.grasps[n] for n in shown})
        Console().print(f"wrote {args.out}")
    return 0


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


def check_out_file(path: str, suffixes: tuple[str, ...] = (), *, new: bool = False):
    """Where an ``--out`` file (or bag folder) may go: a name ending in one of ``suffixes`` (when
    given), in an existing folder, not a folder itself, and not there yet when ``new``."""
    from pathlib import Path

    out = Path(path)
    if suffixes and out.suffix not in suffixes:
        raise DualasmError(f"--out {path}: expected a {' or '.join(suffixes)} file name")
    if not out.parent.is_dir():
        raise DualasmError(f"--out {path}: the folder {out.parent} does not exist; expected an existing one")
    if new and out.exists():
        raise DualasmError(f"--out {path}: exists already; expected a new path (nothing is overwritten)")
    if out.is_dir():
        raise DualasmError(f"--out {path}: is a folder; expected a file name")
    return out


def write_grasps(path: str, grasps: dict) -> None:
    """Grasps per part as JSON (readable) or NPZ (arrays), by the file's suffix."""
    out = check_out_file(path, (".npz", ".json"))
    try:
        _write_grasps(out, grasps)
    except OSError as exc:
        raise DualasmError(f"--out {path}: could not write ({exc.strerror or exc})") from None


def _write_grasps(out, grasps: dict) -> None:
    import json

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


def plan_config(args: argparse.Namespace, task=None):
    """The planner's settings from the flags of :func:`add_plan_flags` (``plan``, ``bench plan``),
    with the assembly-space settings ``task`` needs where no flag gives them."""
    from .planner import PlanConfig

    config = config_from_args(args, PlanConfig)
    if task is None:
        return config
    given = getattr(args, "given", set())
    return config.for_task(task, [k for k in task.space if f"--{k.replace('_', '-')}" in given])


def load_planned_task(args: argparse.Namespace, name: str | None = None):
    """The task ``name`` (default: ``args.task``), with every step's threshold replaced by
    ``--threshold-deg``."""
    import dataclasses

    from .task import load_task

    task = load_task(args.task if name is None else name)
    if args.threshold_deg is not None:
        if not 0.0 <= args.threshold_deg <= 180.0:
            raise DualasmError(f"--threshold-deg {args.threshold_deg}: expected degrees in [0, 180]")
        steps = tuple(dataclasses.replace(s, threshold_deg=args.threshold_deg) for s in task.steps)
        task = dataclasses.replace(task, steps=steps, threshold_deg=args.threshold_deg)
    return task


def add_plan_flags(p: argparse.ArgumentParser) -> None:
    """Every knob of the planner (generated from :class:`dualasm.planner.PlanConfig`), and the
    task override ``--threshold-deg``."""
    from .planner import PlanConfig

    p.add_argument(
        "--threshold-deg",
        type=float,
        default=None,
        help="gravity threshold of every step [deg] (default: the task's)",
    )
    add_config_flags(p, PlanConfig, "planner")


def _cmd_plan(args: argparse.Namespace) -> int:
    import tempfile
    from pathlib import Path

    from rich.console import Console

    from .plan import check_out_folder

    if args.seed < 0:
        raise DualasmError(f"--seed {args.seed}: expected an integer >= 0")
    console = Console(stderr=True, soft_wrap=True)  # messages are lines: not broken mid-path
    config = plan_config(args)  # every flag checked before any work
    with tempfile.TemporaryDirectory() as tmp:
        source = Path(args.task)
        if source.is_dir():  # meshes in assembled pose: infer the task first (`dualasm init`)
            from .precedence import mesh_files

            check_out_folder(args.out, force=args.force, inputs=mesh_files([source]))  # before any work
            console.print(f"{source}: meshes, not a task: inferring the task (as `dualasm init` does)")
            init_task([source], Path(tmp) / f"{source.name}.toml", console, units=args.units)
            args.task = str(Path(tmp) / f"{source.name}.toml")
        return _plan_and_write(args, config, console)


def _plan_and_write(args: argparse.Namespace, config, console) -> int:
    from rich.console import Console

    from .plan import check_out_folder, task_inputs, write_bundle
    from .planner import plan_task
    from .robot import Robot

    task = load_planned_task(args)
    config = plan_config(args, task)
    check_out_folder(args.out, force=args.force, inputs=task_inputs(task))  # before any planning
    robot = Robot.load(task.robot)
    from .threads import fit_to_load
    from .warmup import start

    fit_to_load()  # the cores other processes leave free: faster on a busy machine, the same plan
    start(task.robot)  # the first run after installing: the collision kernel compiled alongside
    judge = None
    if args.verify:
        from .sim import PhysicsJudge
        from .sim._cli import replay_settings

        judge = PhysicsJudge(**replay_settings(args))
    with console.status(f"planning {task.name} (seed {args.seed})") as status:

        def plan_one(task, what: str = ""):
            return plan_task(
                task,
                robot,
                seed=args.seed,
                config=config,
                progress=lambda text: status.update(f"planning {task.name}{what} (seed {args.seed}): {text}"),
                judge=judge,
            )

        plan = plan_one(task)
        if plan.status != "solved" and args.orders > 1:
            from .precedence import other_orders

            console.print(
                f"order 1 of up to {args.orders} (as the task gives it): {plan.status} {plan.reason}"
            )
            status.update("other orders: the blocking graph of the assembled parts")
            for k, other in enumerate(other_orders(task, args.orders - 1), start=2):
                what = f"order {k}: {' -> '.join(p.name for p in other.parts)}"
                tried = plan_one(other, f", {what}")
                console.print(f"{what}: {tried.status} {tried.reason}")
                if tried.status == "solved":
                    plan = tried
                    break
            else:
                console.print("no other order planned; the bundle holds the task's own order")
        status.update(f"writing the bundle to {args.out}")
        path = write_bundle(plan, args.out, force=args.force)
    print_plan_summary(Console(), plan, path)
    if judge is not None and judge.last is not None and plan.status == "solved":
        import json

        from .files import write_text_atomically

        report = judge.last
        verify = path.parent / "verify.json"
        write_text_atomically(verify, json.dumps(report.to_json(), indent=1, allow_nan=False))
        Console().print(f"physics: {report.summary()}; {verify}")
    return 0 if plan.status == "solved" else 1


def print_plan_summary(console, plan, path) -> None:
    from rich.table import Table

    task = plan.task
    steps = Table("step", "adds", "holding arm", "assembling arm", "assembly pose", "grasps (hold, add)")
    for s in plan.steps:
        steps.add_row(
            str(s.index),
            s.added,
            s.holding_arm,
            s.assembling_arm,
            str(s.pose),
            f"{s.hold_grasp}, {s.add_grasp}",
        )
    stats = plan.stats
    times = Table("process [s]", "step 1", "later steps", "total", title="time per process")
    for k, v in stats.process_s.items():
        times.add_row(
            k, f"{stats.first_step.get(k, 0.0):.3f}", f"{stats.later_steps.get(k, 0.0):.3f}", f"{v:.3f}"
        )
    times.add_row("wall", "", "", f"{stats.wall_s:.3f}")
    if plan.steps:
        console.print(steps)
    console.print(times)
    counts = stats.counts
    grasps = ", ".join(f"{n} {g}" for n, g in counts.grasps.items())
    console.print(
        f"grasps: {grasps}; assembly poses {counts.assembly_poses} "
        f"(after the gravity filter, per step: {list(counts.assembly_poses_per_step)}); "
        f"poses tried {counts.poses_tried}, pairs tried {counts.pairs_tried}, "
        f"rounds {counts.attempts}"
    )
    if counts.regrasps:
        from collections import Counter

        turned = ", ".join(
            f"{n} ({k} placement{'s' if k > 1 else ''})" for n, k in Counter(counts.regrasps).items()
        )
        console.print(f"regrasps before step 1, through stable placements: {turned}")
    if plan.status == "solved":
        motion = plan.duration
        console.print(
            f"[green]solved[/] {task.name} seed {plan.seed}: {len(plan.segments)} segments, "
            f"{motion:.1f} s of motion; bundle {path}"
        )
    else:
        console.print(f"[red]failed[/] {task.name} seed {plan.seed}: {plan.reason}; bundle {path}")


def _cmd_check(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.progress import Progress
    from rich.table import Table

    from .plan import CHECKS, MAX_JOINT_STEP, check_plan, read_bundle

    step = MAX_JOINT_STEP if args.max_joint_step is None else args.max_joint_step
    if not step > 0 or step == float("inf"):
        raise DualasmError(f"--max-joint-step {args.max_joint_step}: expected a positive number of radians")
    console = Console()
    bundle = read_bundle(args.bundle)
    total = sum(len(s.q) for s in bundle.segments)
    with Progress(console=Console(stderr=True), transient=True) as progress:
        bar = progress.add_task("checking waypoints", total=total)
        report = check_plan(
            bundle,
            collisions=not args.no_collisions,
            max_joint_step=step,
            progress=lambda n: progress.advance(bar, n),
        )
    table = Table("check", "items", "result", title=f"{args.bundle}: {bundle.task.name} seed {bundle.seed}")
    for check in CHECKS:
        bad = report.failed(check)
        n = report.checked.get(check, "-" if check != "status" else 1)
        table.add_row(check, str(n), "[red]failed[/]" if bad else ("[green]ok[/]" if n != "-" else "skipped"))
    console.print(table)
    for f in report.findings:
        console.print(f"[red]{f.check}[/] at {f.where}: {f.message}")
    console.print("[green]the bundle passes every check[/]" if report.ok else "[red]the bundle fails[/]")
    return 0 if report.ok else 1


def _cmd_export(args: argparse.Namespace) -> int:
    from rich.console import Console

    from .plan import read_bundle

    out = check_out_file(args.out, new=True)
    bundle = read_bundle(args.bundle)
    if args.format == "csv":
        from .export import write_csv

        n = write_csv(bundle, out)
        what = f"{n} waypoints"
    else:
        from .export import write_ros2_bag

        n = write_ros2_bag(bundle, out, storage="mcap" if args.format == "mcap" else "sqlite3")
        what = f"{n} messages ({len(bundle.segments)} trajectories and gripper states)"
    Console().print(f"wrote {out}: {what}")
    return 0


def _cmd_render(args: argparse.Namespace) -> int:
    from rich.console import Console

    from .plan import read_bundle

    out = check_out_file(args.out, (".png", ".gif", ".mp4"))
    bundle = read_bundle(args.bundle)
    from .viz import render_file

    with Console(stderr=True).status(f"rendering {out.name}"):
        n = render_file(bundle, out, width=args.width, height=args.height, fps=args.fps, speed=args.speed)
    Console().print(f"wrote {out}: {n} images of {args.width} x {args.height} pixels")
    return 0


def _cmd_init(args: argparse.Namespace) -> int:
    from rich.console import Console

    from .precedence import part_names

    out = check_out_file(args.out, (".toml",), new=not args.force)
    meshes = out.with_name(f"{out.stem}_meshes")
    if meshes.exists() and not args.force:
        raise DualasmError(f"{meshes}: exists; the meshes of {out.name} go there (--force replaces them)")
    product, order = init_task(
        args.meshes,
        out,
        Console(stderr=True, soft_wrap=True),
        units=args.units,
        name=args.name,
        description=args.description,
        robot_name=args.robot,
        threshold_deg=args.threshold_deg,
        directions=args.directions,
        trials=args.trials,
        base=args.base,
    )
    names = part_names(product)
    Console().print(
        f"wrote {out} and {meshes}/: order {' -> '.join(names[i] for i in order.parts)} "
        f"(the base: {names[order.base]}); `dualasm show {out}` lists it"
    )
    return 0


def init_task(
    sources,
    out,
    console,
    *,
    units: str | None = None,
    name: str | None = None,
    description: str | None = None,
    robot_name: str = "nextage",
    threshold_deg: float = 90.0,
    directions: str = "icosphere2",
    trials: int = 4,
    base: str | None = None,
):
    """`dualasm init`: the task of the meshes ``sources`` written to ``out`` (and its meshes to
    ``OUT_meshes/``); returns the product and its order."""
    import numpy as np

    from .precedence import (
        Headroom,
        ReachMap,
        assembly_orders,
        blocking_graph,
        part_names,
        piece_overlaps,
        read_product,
        task_text,
        write_init,
    )
    from .robot import Robot

    meshes = out.with_name(f"{out.stem}_meshes")
    product = read_product(sources, units)
    base_index = None if base is None else _base_index(product, base)  # before any slow work
    robot = Robot.load(robot_name)
    for note in product.notes:
        console.print(note)
    with console.status(f"blocking graph of {len(product)} parts"):
        graph = blocking_graph(product, sphere=directions)
    orders = assembly_orders(
        product, graph, base=base_index, threshold_deg=threshold_deg, limit=ORDERS_LISTED
    )
    order = orders[0]
    with console.status("where each arm reaches the table from above (IK)"):
        reach = (ReachMap.measure(robot, "left"), ReachMap.measure(robot, "right"))
    headroom = Headroom.measure(robot)

    in_reach: list[bool] = []  # of each task written

    def write(rotations=None) -> None:
        text = task_text(
            product,
            graph,
            order,
            name=name or out.stem,
            description=description,
            meshes_folder=meshes.name,
            robot=robot_name,
            threshold_deg=threshold_deg,
            rotations=rotations,
            others=orders[1:],
            reach=reach,
            headroom=headroom,
        )
        write_init(text, out, meshes)
        in_reach.append(text.in_reach)

    write()  # each part on its most upright placement, to rank the placements from
    from .planner import plan_task, start_rotations
    from .space import GASpace
    from .task import load_task

    loaded = load_task(out)  # what was written loads and validates
    with console.status("start placements: grasps that work at the start and in the assembly"):
        ga = GASpace.build(loaded, robot.arm("left").gripper)
        ranked = start_rotations(loaded, robot, ga)
    base_part = loaded.base.name
    chosen = {part: r[0][0] for part, r in ranked.items() if r}
    tried = ranked[base_part][:trials]
    for k, (R, useful) in enumerate(tried, start=1):
        write({**chosen, base_part: R})
        what = f"base placement {k} of {len(tried)} ({useful} holding grasps)"
        with console.status(f"{what}: planning, seed 0"):
            plan = plan_task(load_task(out), robot, seed=0)
        console.print(f"{what}: {plan.status} {plan.reason}")
        if plan.status == "solved":
            break
    else:  # none planned (or none tried): the most promising placement
        write(chosen)
        if tried:
            console.print(f"none of {len(tried)} base placements planned; kept the most promising")
    if not in_reach[-1]:
        console.print(
            "start poses: the parts do not all fit where the arms reach from above; laid out in rows"
        )
    names = part_names(product)
    touching = [(names[i], names[j]) for i, j in np.argwhere(np.triu(graph.contacts))]
    worst = piece_overlaps(load_task(out), touching)
    if worst:
        o = worst[0]
        console.print(
            f"convex pieces: the deepest overlap with a mate at the assembled pose is {o.part}'s, "
            f"{o.depth * 1e3:.2f} mm into {o.mate} (a smaller decompose_threshold for that part in the "
            "task reduces it)"
        )
    return product, order


#: Orders `dualasm init` lists in the task file's comments (the best one and the next).
ORDERS_LISTED = 5


def _base_index(product, base: str) -> int:
    """The part ``--base`` names: its part name (``part3``) or its file's stem (``3``)."""
    from .errors import did_you_mean
    from .precedence import part_names

    names = part_names(product)
    for candidates in (names, list(product.names)):
        if base in candidates:
            return candidates.index(base)
    raise DualasmError(f"--base {base}: no such part; {did_you_mean(base, names)}")


def _cmd_view(args: argparse.Namespace) -> int:
    import threading
    from pathlib import Path

    from rich.console import Console

    from .plan import is_bundle, read_bundle

    path = Path(args.source)
    if path.is_dir() and not is_bundle(path):
        raise DualasmError(f"{path}: no plan.json here (expected a bundle folder, a task file or a built-in)")
    from .viz import Source, serve

    if path.is_dir():
        source = Source.of_plan(read_bundle(path))
    else:
        from .robot import Robot
        from .task import load_task

        task = load_task(args.source)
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


def _cmd_bench(args: argparse.Namespace) -> int:
    from .bench import run_bench

    return run_bench(args)


def build_parser(words: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """The command line. ``words``: the arguments that are not options; the planner's and the
    grasps' generated flags (which import the planner) are added only to a command named among
    them, so ``dualasm --help`` and the light commands start without it (``None``: to all)."""

    def wanted(command: str) -> bool:
        return words is None or command in words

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
        description="Grasps on planar facets for every part (or one), and antipodal ones on curved faces "
        "where the facets give few: counts, facet pairs, antipodal grasps, "
        "how many the table and the other parts leave free at the start poses, and the stable "
        "placements. Cached on disk (~/.cache/dualasm or $DUALASM_CACHE).",
    )
    p.add_argument("task", metavar="TASK_OR_FILE", help="built-in task name or path to a task .toml")
    p.add_argument("--part", help="only this part")
    p.add_argument("--out", metavar="FILE", help="write the grasps (part frame) to FILE.json or FILE.npz")
    p.add_argument("--no-cache", action="store_true", help="synthesise again and do not write the cache")
    if wanted("grasps"):
        grasp_flags(p)
    p.set_defaults(func=_cmd_grasps)

    p = sub.add_parser(
        "plan",
        usage="dualasm plan TASK_OR_FILE --out DIR [--seed N] [options]",
        help="plan a task end to end and write its plan bundle",
        description="Plan the whole assembly (grasps, assembly poses, IK, motions under the gravity "
        "constraint) and write the bundle (plan.json, task.toml, robot/, parts/) to --out. A failed "
        "plan is written too, with its reason; the exit status is then 1.",
    )
    p.add_argument(
        "task",
        metavar="TASK_OR_FILE",
        help="built-in task name, path to a task .toml, or a folder of meshes in assembled pose (the task is "
        "inferred first, as `dualasm init` does, and kept in the bundle)",
    )
    p.add_argument(
        "--out",
        required=True,
        metavar="DIR",
        help="folder for the plan bundle: new, empty, or a bundle to replace with --force (never a folder "
        "holding the task's own files)",
    )
    p.add_argument(
        "--orders",
        type=whole(1),
        default=1,
        metavar="K",
        help="when the task's order fails, plan up to K - 1 other orders onto the same base, the best "
        "first (inferred from the parts' assembled shapes, as `dualasm init` ranks them), and keep the "
        "first that plans (default: 1, the task's order only)",
    )
    p.add_argument(
        "--units", choices=("mm", "cm", "m"), help="a mesh folder's unit (default: guessed from the size)"
    )
    p.add_argument("--force", action="store_true", help="replace the bundle already in --out")
    p.add_argument(
        "--seed", type=int, default=0, metavar="N", help="seed of every random choice (default: 0)"
    )
    p.add_argument(
        "--verify",
        action="store_true",
        help="replay every plan whose motions succeed in physics (as `dualasm verify`); a part leaving its "
        "seat rules out that step's pose and grasp pair and the search goes on; the last replay's report "
        "goes into the bundle as verify.json",
    )
    from .sim._cli import add_physics_flags

    add_physics_flags(p)
    if wanted("plan"):
        add_plan_flags(p)
    p.set_defaults(func=_cmd_plan)

    p = sub.add_parser(
        "check",
        help="re-check a plan bundle with the exact checker",
        description="Check every waypoint of a bundle on its own: joint limits, joint steps at most "
        "max_joint_step [rad], collisions by coal on the URDF and the part meshes (contact only "
        "between an inserted part and the sub-assembly during its insertion), the gravity "
        "threshold of every seated part, no part jumping between hands, and the final relative "
        "poses (0.1 mm, 0.001 rad). Exit status 1 when a check fails.",
    )
    p.add_argument("bundle", metavar="DIR", help="a folder written by `dualasm plan`")
    p.add_argument("--no-collisions", action="store_true", help="skip the (slowest) collision check")
    p.add_argument(
        "--max-joint-step",
        type=float,
        default=None,
        metavar="RAD",
        help="largest joint change allowed between waypoints [rad] (default: the planner's promise, 0.02, "
        "whatever the bundle states)",
    )
    p.set_defaults(func=_cmd_check)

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
    p.add_argument(
        "--width", type=whole(16, 4096), default=640, metavar="PX", help="image width [pixels] (default: 640)"
    )
    p.add_argument(
        "--height",
        type=whole(16, 4096),
        default=480,
        metavar="PX",
        help="image height [pixels] (default: 480)",
    )
    p.add_argument("--fps", type=positive, default=15.0, help="video frames per second (default: 15)")
    p.add_argument(
        "--speed", type=positive, default=4.0, help="video time per plan time (default: 4, faster)"
    )
    p.set_defaults(func=_cmd_render)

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
        "checks that the task loads.",
    )
    p.add_argument("meshes", nargs="+", metavar="MESHES", help="a folder of meshes, or mesh files")
    p.add_argument("--out", required=True, metavar="TASK.toml", help="the task file to write")
    p.add_argument(
        "--units", choices=("mm", "cm", "m"), help="the meshes' unit (default: guessed from the size)"
    )
    p.add_argument("--name", help="the task's name (default: the file's stem)")
    p.add_argument("--description", help="one line on what the product is (default: its parts' names)")
    p.add_argument("--robot", default="nextage", help="built-in robot or robot config (default: nextage)")
    p.add_argument(
        "--threshold-deg",
        type=positive,
        default=90.0,
        metavar="DEG",
        help="gravity threshold of every step [deg] (default: 90)",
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
    p.add_argument("--force", action="store_true", help="replace TASK.toml and its meshes")
    p.set_defaults(func=_cmd_init)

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

    from .sim._cli import add_sim_parsers

    add_sim_parsers(sub)
    from .bench import add_bench_parser

    add_bench_parser(sub, _cmd_bench, with_plan_flags=wanted("bench") and wanted("plan"))
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser([a for a in argv if not a.startswith("-")])
    args = parser.parse_args(argv)
    args.given = {a.split("=")[0] for a in argv if a.startswith("--")}  # the flags the user gave
    level = [logging.WARNING, logging.INFO, logging.DEBUG][min(args.verbose, 2)]
    logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s")
    try:
        return args.func(args)
    except DualasmError as exc:
        print(f"dualasm: error: {exc}", file=sys.stderr)  # noqa: T201
        return 2
    except KeyboardInterrupt:
        print("dualasm: interrupted (nothing half-written is left behind)", file=sys.stderr)  # noqa: T201
        return 130


if __name__ == "__main__":
    sys.exit(main())
