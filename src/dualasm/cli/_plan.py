"""``dualasm plan`` and ``dualasm check``: a task planned into its bundle, a bundle re-checked."""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

from ..errors import DualasmError
from ._common import (
    add_plan_flags,
    add_replay_flags,
    messages,
    open_task,
    plan_config,
    replay_config,
    stop_if_interrupted,
)
from ._flags import whole


def add_parsers(sub, wanted) -> None:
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
    add_replay_flags(p)
    if wanted("plan"):  # the generated flags import the planner
        add_plan_flags(p)
    p.set_defaults(func=_cmd_plan)
    _add_check(sub)


def _add_check(sub) -> None:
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


def _cmd_plan(args: argparse.Namespace) -> int:
    from ..plan import check_out_folder

    if args.seed < 0:
        raise DualasmError(f"--seed {args.seed}: expected an integer >= 0")
    console = messages()
    plan_config(args)  # every flag checked before any work
    physics = replay_config(args) if args.verify else None
    with tempfile.TemporaryDirectory() as tmp:
        source = Path(args.task)
        if source.is_dir() and _bundle_not_meshes(source, console):
            pass  # a built-in task of the bundle's name: planned as such
        elif source.is_dir():  # meshes in assembled pose: infer the task first (`dualasm init`)
            from ..precedence import mesh_files
            from ..workflows import InferOptions
            from ._init import infer

            check_out_folder(args.out, force=args.force, inputs=mesh_files([source]))  # before any work
            console.print(f"{source}: meshes, not a task: inferring the task (as `dualasm init` does)")
            args.task = str(Path(tmp) / f"{source.name}.toml")
            infer([source], Path(args.task), InferOptions(units=args.units), console)
        return _plan_and_write(args, physics, console)


def _bundle_not_meshes(folder: Path, console) -> bool:
    """Whether ``folder`` is a plan bundle whose name is also a built-in task's (the task meant:
    ``dualasm plan rings`` where an earlier ``--out rings`` wrote a bundle); a bundle of another
    name is an error, not a folder of meshes."""
    from ..plan import is_bundle
    from ..task import builtin_tasks

    if not is_bundle(folder):
        return False
    if str(folder) in builtin_tasks():
        console.print(f"{folder}/ here is a plan bundle, not meshes: planning the built-in task {folder}")
        return True
    raise DualasmError(f"{folder}: a plan bundle (plan.json), not a task file or a folder of meshes")


def _plan_and_write(args: argparse.Namespace, physics, console) -> int:
    from rich.console import Console

    from ..plan import check_out_folder, task_inputs, write_bundle
    from ..robot import Robot
    from ..threads import fit_to_load
    from ..warmup import start
    from ..workflows import plan_product, write_verdict

    task = open_task(args)
    config = plan_config(args, task)
    check_out_folder(args.out, force=args.force, inputs=task_inputs(task))  # before any planning
    robot = Robot.load(task.robot)
    fit_to_load()  # the cores other processes leave free: faster on a busy machine, the same plan
    start(task.robot)  # the first run after installing: the collision kernel compiled alongside
    with console.status(f"planning {task.name} (seed {args.seed})") as status:

        def progress(text: str) -> None:
            stop_if_interrupted()
            status.update(f"planning {task.name} (seed {args.seed}): {text}")

        outcome = plan_product(
            task, robot, config, seed=args.seed, orders=args.orders, physics=physics, progress=progress
        )
        _print_orders(console, outcome.tried, args.orders)
        stop_if_interrupted()
        status.update(f"writing the bundle to {args.out}")
        path = write_bundle(outcome.plan, args.out, force=args.force)
    print_plan_summary(Console(), outcome.plan, path)
    if outcome.verdict is not None:
        verify = write_verdict(outcome.verdict, path.parent)
        Console().print(f"physics: {outcome.verdict.summary()}; {verify}")
    return 0 if outcome.plan.solved else 1


def _print_orders(console, tried, orders: int) -> None:
    """Each order planned after the task's own, and how it went."""
    if len(tried) <= 1 and (orders <= 1 or tried[0].status == "solved"):
        return
    first = tried[0]
    console.print(f"order 1 of up to {orders} (as the task gives it): {first.status} {first.reason}")
    for k, t in enumerate(tried[1:], start=2):
        console.print(f"order {k}: {' -> '.join(t.parts)}: {t.status} {t.reason}")
    if tried[-1].status != "solved":
        console.print("no other order planned; the bundle holds the task's own order")


def print_plan_summary(console, plan, path) -> None:
    """The steps, the time per process, what was tried, and the outcome."""
    from collections import Counter

    from rich.table import Table

    steps = Table("step", "adds", "holding arm", "assembling arm", "assembly pose", "grasps (hold, add)")
    for s in plan.steps:
        steps.add_row(
            str(s.index),
            s.added,
            "the table" if s.on_table else s.holding_arm,
            s.assembling_arm,
            "on the table" if s.on_table else str(s.pose),
            f"-, {s.add_grasp}" if s.on_table else f"{s.hold_grasp}, {s.add_grasp}",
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
    n = stats.counts
    grasps = ", ".join(f"{name} {g}" for name, g in n.grasps.items())
    console.print(
        f"grasps: {grasps}; assembly poses {n.assembly_poses} "
        f"(after the gravity filter, per step: {list(n.assembly_poses_per_step)}); "
        f"poses tried {n.poses_tried}, pairs tried {n.pairs_tried}, rounds {n.attempts}"
    )
    if n.on_table and plan.solved:
        console.print(
            f"the sub-assembly rests on the table where the base starts (no hand can hold it: {n.on_table})"
        )
    downs = [s for s in plan.steps if s.put_down]
    if downs and plan.solved:
        after = ", ".join(str(s.index) for s in downs)
        console.print(
            f"the sub-assembly is set down where the base started after step {after} and taken up "
            f"again with another grasp (no hand can hold it for every step: {n.put_down})"
        )
    if n.regrasps:
        turned = ", ".join(
            f"{p} ({k} placement{'s' if k > 1 else ''})" for p, k in Counter(n.regrasps).items()
        )
        console.print(f"regrasps before step 1, through stable placements: {turned}")
    if plan.solved:
        console.print(
            f"[green]solved[/] {plan.task.name} seed {plan.seed}: {len(plan.segments)} segments, "
            f"done in {plan.duration:.1f} s ({plan.motion_s:.1f} s of arm motion); bundle {path}"
        )
    else:
        console.print(f"[red]failed[/] {plan.task.name} seed {plan.seed}: {plan.reason}; bundle {path}")


def _cmd_check(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.progress import Progress
    from rich.table import Table

    from ..plan import CHECKS, MAX_JOINT_STEP, check_plan, read_bundle

    step = MAX_JOINT_STEP if args.max_joint_step is None else args.max_joint_step
    if not step > 0 or step == float("inf"):
        raise DualasmError(f"--max-joint-step {args.max_joint_step}: expected a positive number of radians")
    console = Console()
    plan = read_bundle(args.bundle)
    with Progress(console=Console(stderr=True), transient=True) as progress:
        bar = progress.add_task("checking waypoints", total=sum(len(s.q) for s in plan.segments))
        report = check_plan(
            plan,
            collisions=not args.no_collisions,
            max_joint_step=step,
            progress=lambda n: progress.advance(bar, n),
        )
    table = Table("check", "items", "result", title=f"{args.bundle}: {plan.task.name} seed {plan.seed}")
    for check in CHECKS:
        n = report.checked.get(check, "-" if check != "status" else 1)
        result = "[red]failed[/]" if report.failed(check) else ("[green]ok[/]" if n != "-" else "skipped")
        table.add_row(check, str(n), result)
    console.print(table)
    for f in report.findings:
        console.print(f"[red]{f.check}[/] at {f.where}: {f.message}")
    console.print("[green]the bundle passes every check[/]" if report.ok else "[red]the bundle fails[/]")
    return 0 if report.ok else 1
