"""``dualasm bench``: one subcommand per benchmark, each a config (its flags) and a report of
what its runner measured, found through :data:`BENCHES`."""

from __future__ import annotations

import argparse
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from .. import bench as c
from ._common import add_plan_flags, open_task, plan_config, seeds
from ._flags import add_config_flags, config_from_args


@dataclass(frozen=True)
class Bench:
    help: str
    config: type
    """Its config dataclass: the docstring its description, the fields its flags."""
    report: Callable[..., None]
    """Runs it with ``(config, args, console)`` and prints (and writes) what it measured."""


def add_parsers(sub, wanted) -> None:
    bench = sub.add_parser("bench", help="benchmarks (speed against reference libraries, the paper's tables)")
    which = bench.add_subparsers(dest="bench", required=True, metavar="BENCH")
    for name, b in BENCHES.items():
        doc = " ".join((b.config.__doc__ or "").split())
        p = which.add_parser(name, help=b.help, description=doc)
        add_config_flags(p, b.config, f"bench {name}")
        if name == "plan" and wanted("plan"):  # the planner's flags import the planner
            add_plan_flags(p)
        p.set_defaults(func=_cmd_bench)


def _cmd_bench(args: argparse.Namespace) -> int:
    from rich.console import Console

    from ..bench import machine_report

    b = BENCHES[args.bench]
    config = config_from_args(args, b.config)  # every flag checked before any work
    console = Console()
    console.print(machine_report())
    b.report(config, args, console)
    return 0


def _fk(config: c.FkBench, args, console) -> None:
    from ..bench import bench_fk
    from ..robot import Robot

    robot = Robot.load(config.robot)
    r = bench_fk(robot, config.configs, config.runs, config.seed)
    console.print(
        f"fk on {robot.config.name} ({robot.dof} planned joints, {len(robot.links)} links), "
        f"{config.configs} configurations, seed {config.seed}, median of {config.runs} runs:\n"
        f"  dualasm batched  {r.ours:>12,.0f} configs/s\n"
        f"  pinocchio loop   {r.pinocchio:>12,.0f} configs/s\n"
        f"  ratio            {r.ratio:>12.1f} x\n"
        f"  max |difference| {r.max_error:.2e}"
    )


def _ik(config: c.IkBench, args, console) -> None:
    from ..bench import bench_ik
    from ..robot import Robot

    robot = Robot.load(config.robot)
    r = bench_ik(robot, config.targets, config.runs, config.seed, config.reference_targets)
    console.print(
        f"ik on {robot.config.name}, {config.targets} targets per arm (pinocchio loop: "
        f"{config.reference_targets}), seed {config.seed}, median of {config.runs} runs:"
    )
    for side, a in r.items():
        console.print(
            f"  {side:<5} dualasm batched {a.ours:>9,.0f} solves/s, success {a.ours_success:.1%}\n"
            f"        pinocchio loop  {a.pinocchio:>9,.0f} solves/s, success "
            f"{a.pinocchio_success:.1%}   ratio {a.ratio:.0f} x"
        )


def _cd(config: c.CdBench, args, console) -> None:
    from ..bench import bench_cd
    from ..robot import Robot

    robot = Robot.load(config.robot)
    r = bench_cd(robot, config.task, config.configs, config.exact_configs, config.runs, config.seed)
    console.print(
        f"cd on {robot.config.name} in the {config.task} scene ({r.spheres} spheres), "
        f"seed {config.seed}:\n"
        f"  fast checker   {r.fast:>10,.0f} configs/s (median of {config.runs} runs of {config.configs})\n"
        f"  coal exact     {r.exact:>10,.0f} configs/s ({config.exact_configs} configs)\n"
        f"  ratio          {r.ratio:>10.0f} x\n"
        f"  false negatives {r.false_negatives} of {config.exact_configs}; false positives "
        f"{r.false_positive_rate:.1%} of the exactly free ({r.free:.1%} free)"
    )


def _grasps(config: c.GraspsBench, args, console) -> None:
    from ..bench import bench_grasps

    r = bench_grasps(config.task, config.runs, config.seed, config.exact_poses)
    console.print(f"grasps of {config.task}, median of {config.runs} runs:")
    for name, seconds in r.synthesis_s.items():
        console.print(f"  synthesis {name:<8} {r.counts[name]:>5} grasps in {seconds * 1e3:7.1f} ms")
    console.print(
        f"  hand checks near contact: {r.rate:>12,.0f} hand poses/s vectorised, "
        f"{r.exact_rate:,.0f}/s coal loop ({r.rate / r.exact_rate:.0f} x)\n"
        f"  false negatives {r.false_negatives} of {config.exact_poses}; false positives "
        f"{r.false_positive_rate:.1%} of the free\n"
        f"  whole G-A space ({r.poses} assembly poses): {r.space_checks:,} hand poses in "
        f"{r.space_s:.3f} s"
    )


def _rrt(config: c.RrtBench, args, console) -> None:
    from ..bench import bench_rrt

    rows = bench_rrt(config.tasks.split(","), config.queries, config.seed, config.time_limit)
    console.print(
        f"rrt: {config.queries} queries per setting, time limit {config.time_limit} s, seed {config.seed}"
    )
    for r in rows:
        ours, ompl = r.ours, r.ompl
        console.print(
            f"  {r.label:<26} ours {ours.success:5.0%} median {ours.median_s * 1e3:7.1f} ms "
            f"p90 {ours.p90_s * 1e3:7.1f} ms | OMPL {ompl.success:5.0%} median "
            f"{ompl.median_s * 1e3:7.1f} ms p90 {ompl.p90_s * 1e3:7.1f} ms | "
            f"{ompl.median_s / ours.median_s:.1f} x"
        )
        if r.rejected is not None:
            console.print(
                f"  {'':<26} samples breaking gravity: {r.rejected[0]:.1%} uniform, "
                f"{r.rejected[1]:.1%} after projection"
            )


#: Medians on a 2-core machine, busy or not, that `bench plan` prints beside its own [s].
PLAN_TARGETS = {"rings": 0.5, "blocks": 1.5}
#: ... the whole warm `dualasm plan` command's, quiet [s] ...
COMMAND_TARGETS = {"rings": 1.2, "blocks": 2.5}
#: ... and the first plan's after installing, its planning [s].
COLD_TARGET_S = 8.0


def _plan(config: c.PlanBench, args, console) -> None:
    from ..bench import bench_plan

    chosen = seeds(config.seeds)
    for name in config.tasks.split(","):

        def show(seed, row, name=name):
            extra = f" check {row.check}" if row.check is not None else ""
            console.print(
                f"  {name} seed {seed}: {row.status} in {row.wall_s:.2f} s on {row.threads} "
                f"thread{'s' if row.threads > 1 else ''}, done in {row.motion_s:.1f} s "
                f"({row.arm_motion_s:.1f} s of arm motion), plan "
                f"{row.digest}{extra} {row.reason}"
            )

        task = open_task(args, name)
        r = bench_plan(task, chosen, plan_config(args, task), config.check, show)
        target = f" (target {PLAN_TARGETS[name]:g} s)" if name in PLAN_TARGETS else ""
        console.print(
            f"plan {name}: {r.solved}/{len(chosen)} solved, median {r.median_s:.2f} s{target}, "
            f"p90 {r.p90_s:.2f} s; done in {r.motion_median_s:.1f} s, {r.arm_motion_median_s:.1f} s of "
            "arm motion (medians)"
        )
        for label, per in (("step 1", r.first_median), ("later steps", r.later_median)):
            console.print(f"  {label:<12} " + ", ".join(f"{k} {v:.3f} s" for k, v in per.items()))
        _commands(name, chosen[0], config, console)


def _spread(values: list[float]) -> str:
    import numpy as np

    return f"median {np.median(values):.2f} s, p90 {np.percentile(values, 90):.2f} s"


def _commands(name: str, seed: int, config: c.PlanBench, console) -> None:
    """The whole `dualasm plan` command, warm and cold, as `--commands` and `--cold` ask."""
    from ..bench import time_commands

    if config.commands:
        with console.status(f"{name}: timing the plan command ({config.commands} runs)"):
            runs = time_commands(name, seed, config.commands, cold=False)
        target = f" (target {COMMAND_TARGETS[name]:g} s)" if name in COMMAND_TARGETS else ""
        console.print(
            f"  command      `dualasm plan {name}` {_spread([r.command_s for r in runs])}{target}, "
            f"planning {_spread([r.plan_s for r in runs])} ({len(runs)} runs, warm caches)"
        )
    if config.cold:
        with console.status(f"{name}: the first plan after installing ({config.cold} runs, empty caches)"):
            runs = time_commands(name, seed, config.cold, cold=True)
        console.print(
            f"  first plan   planning {_spread([r.plan_s for r in runs])} (target {COLD_TARGET_S:g} s), "
            f"command {_spread([r.command_s for r in runs])} ({len(runs)} runs, empty caches: every "
            "kernel compiled)"
        )


def _scale(config: c.ScaleBench, args, console) -> None:
    from rich.table import Table

    from ..bench import (
        SCALE_DEFAULT_TASKS,
        SCALE_QUICK_TASKS,
        bench_scale,
        check_scale_names,
        machine_report,
        summarise_scale,
        write_scale,
    )

    names = list(
        SCALE_QUICK_TASKS
        if config.quick
        else (config.tasks.split(",") if config.tasks else SCALE_DEFAULT_TASKS)
    )
    chosen = [0] if config.quick else seeds(config.seeds)
    check_scale_names(names)  # a bad name is an error now, not a row after minutes of planning

    def said(row) -> None:
        console.print(
            f"  {row.task} seed {row.seed}: {row.status} in {row.plan_s:.2f} s, {row.poses_tried} poses, "
            f"{row.pairs_tried} pairs, {row.peak_mib:.0f} MiB" + (f" ({row.reason})" if row.reason else "")
        )

    rows = bench_scale(names, chosen, progress=said)
    head = ("task", "steps", "solved", "median [s]", "p90 [s]", "poses", "pairs", "peak [MiB]")
    table = Table(*head, title=f"seeds {chosen[0]}..{chosen[-1]}, medians")
    for s in summarise_scale(rows):
        figures = (f"{s.median_s:.2f}", f"{s.p90_s:.2f}", f"{s.poses_tried:.0f}", f"{s.pairs_tried:.0f}")
        table.add_row(s.task, str(s.steps), s.solved, *figures, f"{s.peak_mib:.0f}")
    console.print(table)
    written = write_scale(rows, Path(config.out), machine_report())
    console.print("wrote " + ", ".join(str(p) for p in written))


def _decompose(config: c.DecomposeBench, args, console) -> None:
    from rich.console import Console
    from rich.table import Table

    from ..bench import DECOMPOSE_ASSEMBLIES, bench_decompose, check_decompose_names

    names: list[str] = config.assemblies.split(",") if config.assemblies else list(DECOMPOSE_ASSEMBLIES)
    check_decompose_names(names)
    with Console(stderr=True).status("decompose") as status:
        rows = bench_decompose(
            names, unknown=not config.known_only, progress=lambda text: status.update(f"decompose: {text}")
        )
    table = Table(
        "assembly",
        "meshes",
        "pieces",
        "first [s]",
        "unknown [s]",
        "later [s]",
        title="convex decomposition: first run, first run without shipped pieces, later run",
    )
    for r in rows:
        unknown = "-" if r.unknown_s is None else f"{r.unknown_s:.2f}"
        cells = (str(r.meshes), str(r.pieces), f"{r.first_s:.2f}", unknown, f"{r.later_s:.2f}")
        table.add_row(r.assembly, *cells)
    console.print(table)


def _peers(config: c.PeersBench, args, console) -> None:
    import statistics

    from rich.console import Console
    from rich.table import Table

    from ..bench import bench_peers, machine_report, number, write_peers
    from ..robot import Robot

    with Console(stderr=True).status("peers") as status:
        rows = bench_peers(
            Robot.load(config.robot),
            repeats=config.repeats,
            quick=config.quick,
            seed=config.seed,
            progress=lambda text: status.update(f"peers: {text}"),
        )
    table = Table(
        "stage", "unit", "dualasm", "peer", "ratio", "note", title=f"{config.repeats} repeats, medians"
    )
    for r in rows:
        peer = f"{r.peer_name} {number(statistics.median(r.peer))}"
        table.add_row(r.stage, r.unit, number(statistics.median(r.ours)), peer, f"{r.ratio:.1f} x", r.note)
    console.print(table)
    md, csv_file = write_peers(rows, Path(config.out), machine_report())
    console.print(f"wrote {md} and {csv_file}")


def _paper(config: c.PaperBench, args, console) -> None:
    from ._paper import run_paper

    run_paper(config, console)


def _verify(config: c.VerifyBench, args, console) -> None:
    from ..bench import bench_verify

    for name in config.tasks.split(","):

        def line(row, name=name):
            what = f"{name} seed {row.seed}{'' if row.gravity else ' without gravity'}"
            if row.verdict is None:
                console.print(f"  {what}: {row.status} {row.reason}")
                return
            console.print(
                f"  {what}: {row.verdict}, worst drift {row.worst_mm:.1f} mm {row.left}; "
                f"{row.simulated_s:.0f} s simulated in {row.wall_s:.2f} s"
            )

        task = open_task(argparse.Namespace(task=name))
        r = bench_verify(task, seeds(config.seeds), controls=config.controls, progress=line)
        kept = [x for x in r.rows if x.gravity]
        lost = [x for x in r.rows if not x.gravity and x.verdict is not None]
        controls = ""
        if config.controls:
            failed = sum(x.verdict == "failed" for x in lost)
            controls = f"; without gravity {failed}/{len(lost)} replays lose a part"
        console.print(
            f"verify {name}: {sum(x.verdict == 'passed' for x in kept)}/{len(kept)} plans pass, "
            f"median {r.median_wall_s:.2f} s to verify a plan, {r.median_rate:.1f} simulated s "
            f"per wall s{controls}"
        )


def _view(config: c.ViewBench, args, console) -> None:
    from ..bench import bench_view
    from ..errors import DualasmError
    from ..plan import read_bundle
    from ..planner import plan_task
    from ..robot import Robot

    if config.bundle:
        plan, what = read_bundle(config.bundle), config.bundle
    else:
        task = open_task(argparse.Namespace(task=config.task))
        plan, what = (
            plan_task(task, Robot.load(task.robot), seed=config.seed),
            f"{config.task} seed {config.seed}",
        )
        if not plan.solved:
            raise DualasmError(f"{what} did not plan: {plan.reason}")
    r = bench_view(plan, config.seconds, config.speed, config.browser)
    console.print(
        f"view {what}: {r.parts} parts, "
        f"{r.waypoints} waypoints; served in {r.served_s:.2f} s, page loaded in "
        f"{r.loaded_s:.2f} s\n  playing at {config.speed:g} x for {config.seconds:g} s: "
        f"{r.updates_per_s:.1f} scene updates/s, page {r.playing_fps:.1f} frames/s "
        f"(idle {r.idle_fps:.1f})"
    )


def _dataset(config: c.DatasetBench, args, console) -> None:
    import tempfile

    from ..bench import bench_dataset, dataset_table
    from ._common import check_out_file

    out = check_out_file(config.out, (".md",)) if config.out else None

    def line(r) -> None:
        console.print(
            f"  {r.name}: {r.parts} parts, init {r.init_s or 0:.0f} s, plan {r.plan_s or 0:.0f} s, "
            f"{'solved' if r.solved else 'not solved'}, seats {r.kept}/{r.judged}/{r.placed}"
            + (f"; {r.failure}" if r.failure else "")
        )

    with tempfile.TemporaryDirectory(prefix="dualasm-dataset-") as work:
        rows = bench_dataset(config, Path(work), progress=line)
    table = dataset_table(rows)
    console.print(table, markup=False, highlight=False, soft_wrap=True)
    if out is not None:
        flags = " --cold" if config.cold else ""
        out.write_text(f"# `dualasm bench dataset --folder {config.folder}{flags}`\n\n{table}")
        console.print(f"wrote {out}")


BENCHES: dict[str, Bench] = {
    "fk": Bench("batched forward kinematics vs a per-configuration pinocchio loop", c.FkBench, _fk),
    "ik": Bench("batched IK vs a per-target pinocchio IK loop", c.IkBench, _ik),
    "cd": Bench("fast collision/validity check vs coal's exact check", c.CdBench, _cd),
    "grasps": Bench("grasp synthesis and hand collision checks", c.GraspsBench, _grasps),
    "rrt": Bench("our RRT-Connect vs OMPL's, with and without the gravity constraint", c.RrtBench, _rrt),
    "plan": Bench(
        "the whole planner on built-in tasks over seeds (targets: rings 0.5 s, blocks 1.5 s)",
        c.PlanBench,
        _plan,
    ),
    "scale": Bench(
        "plan time, poses and pairs tried and peak memory against the number of parts", c.ScaleBench, _scale
    ),
    "dataset": Bench(
        "folders of CAD meshes through init, plan, check and verify: a table of what came through",
        c.DatasetBench,
        _dataset,
    ),
    "decompose": Bench(
        "seconds spent decomposing the Fabrica meshes, on a first and a later run",
        c.DecomposeBench,
        _decompose,
    ),
    "paper": Bench(
        "the paper's experiments (its Tables 2 to 6) on rings and blocks, beside its figures",
        c.PaperBench,
        _paper,
    ),
    "peers": Bench(
        "dualasm against the libraries a user would pick: FK and IK (pinocchio), collision (coal), "
        "RRT (OMPL)",
        c.PeersBench,
        _peers,
    ),
    "verify": Bench(
        "plans replayed in physics over seeds: verdicts, time to verify, simulated s per wall s",
        c.VerifyBench,
        _verify,
    ),
    "view": Bench(
        "the browser viewer playing a plan: scene updates/s and the page's frames/s", c.ViewBench, _view
    ),
}
