"""The ``dualasm bench`` subcommands."""

from __future__ import annotations

import argparse
from pathlib import Path

from rich.console import Console

from .._flags import positive, whole
from ._machine import machine_report

_count, _seed, _seconds = whole(1), whole(0), positive


def _robot_flag(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--robot", default="nextage", help="built-in robot or robot config file (default: nextage)"
    )


def _out_flag(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--out", default="bench-results", metavar="DIR", help="folder for the tables (default: bench-results)"
    )


def add_bench_parser(sub, handler, *, with_plan_flags: bool = True) -> None:
    bench = sub.add_parser("bench", help="benchmarks (speed against reference libraries)")
    which = bench.add_subparsers(dest="bench", required=True, metavar="BENCH")
    fk = which.add_parser(
        "fk",
        help="batched forward kinematics vs a per-configuration pinocchio loop",
        description="Configurations/s of dualasm's batched FK (every link's world pose) "
        "against a pinocchio loop producing the same output, on the same URDF.",
    )
    _robot_flag(fk)
    fk.add_argument(
        "--configs", type=_count, default=10_000, help="configurations per batch (default: 10000)"
    )
    fk.add_argument("--runs", type=_count, default=7, help="timed runs; the median is reported (default: 7)")
    fk.add_argument("--seed", type=_seed, default=0, help="seed of the random configurations (default: 0)")
    fk.set_defaults(func=handler)
    ik = which.add_parser(
        "ik",
        help="batched IK vs a per-target pinocchio IK loop",
        description="IK solves/s and success rate on reachable targets (forward kinematics "
        "of random in-limit configurations) of both arms; tolerances 1 mm, 0.01 rad.",
    )
    _robot_flag(ik)
    ik.add_argument("--targets", type=_count, default=1000, help="targets per arm (default: 1000)")
    ik.add_argument(
        "--reference-targets",
        type=_count,
        default=200,
        help="targets per arm for the (slow) pinocchio loop (default: 200)",
    )
    ik.add_argument("--runs", type=_count, default=5, help="timed runs; the median is reported (default: 5)")
    ik.add_argument("--seed", type=_seed, default=0, help="seed of the targets and restarts (default: 0)")
    ik.set_defaults(func=handler)
    cd = which.add_parser(
        "cd",
        help="fast collision/validity check vs coal's exact check",
        description="Configurations/s of the fast checker (spheres and convex pieces) "
        "against coal on the URDF geometry and part meshes, on a built-in task scene "
        "(table, parts at their start poses, a part in each hand); false negatives must be 0.",
    )
    _robot_flag(cd)
    cd.add_argument(
        "--task", default="rings", help="built-in task or task file for the scene (default: rings)"
    )
    cd.add_argument(
        "--configs", type=_count, default=10_000, help="configurations for the fast check (default: 10000)"
    )
    cd.add_argument(
        "--exact-configs",
        type=_count,
        default=2000,
        help="configurations for coal's (slow) check (default: 2000)",
    )
    cd.add_argument(
        "--runs", type=_count, default=7, help="timed runs of the fast check; median (default: 7)"
    )
    cd.add_argument("--seed", type=_seed, default=0, help="seed of the configurations and grips (default: 0)")
    cd.set_defaults(func=handler)
    gr = which.add_parser(
        "grasps",
        help="grasp synthesis and hand collision checks",
        description="Synthesis time per part; hand poses checked per second, vectorised vs a "
        "per-pose coal loop, near contact; the time to check a task's whole G-A space "
        "(all grasps at the start poses and at every assembly pose).",
    )
    gr.add_argument("--task", default="rings", help="built-in task or task file (default: rings)")
    gr.add_argument(
        "--exact-poses", type=_count, default=3000, help="hand poses for coal's loop (default: 3000)"
    )
    gr.add_argument("--runs", type=_count, default=5, help="timed runs; the median is reported (default: 5)")
    gr.add_argument("--seed", type=_seed, default=0, help="seed of the poses (default: 0)")
    gr.set_defaults(func=handler)
    rr = which.add_parser(
        "rrt",
        help="our RRT-Connect vs OMPL's, with and without the gravity constraint",
        description="The holding arm carries a task's base with its first part placed, between "
        "random configurations that keep that part seated; both planners use the same state "
        "check and edge resolution. Success rate, median and 90th-percentile time.",
    )
    rr.add_argument(
        "--tasks", default="rings,blocks", help="comma-separated built-in tasks (default: rings,blocks)"
    )
    rr.add_argument("--queries", type=_count, default=20, help="start/goal pairs per setting (default: 20)")
    rr.add_argument("--time-limit", type=_seconds, default=2.0, help="per query [s] (default: 2)")
    rr.add_argument("--seed", type=_seed, default=0, help="seed of the queries and planners (default: 0)")
    rr.set_defaults(func=handler)
    pl = which.add_parser(
        "plan",
        usage="dualasm bench plan [--tasks NAMES] [--seeds 0-9] [--check] [planner options]",
        help="the whole planner on built-in tasks over seeds (targets: rings < 2 s, blocks < 3 s)",
        description="Plan each task once per seed (after an untimed warm-up): solved plans, "
        "median and 90th-percentile wall time [s], and the median time per process for the first "
        "step and the later ones. --check re-checks every solved bundle with the exact checker.",
    )
    pl.add_argument("--tasks", default="rings,blocks", help="comma-separated tasks (default: rings,blocks)")
    pl.add_argument("--seeds", default="0-9", help="seeds, as 0-9 or 0,3,5 (default: 0-9)")
    pl.add_argument("--check", action="store_true", help="re-check every solved bundle (slower)")
    if with_plan_flags:  # they import the planner: only for `bench plan` itself
        from ..cli import add_plan_flags

        add_plan_flags(pl)
    pl.set_defaults(func=handler)
    sc = which.add_parser(
        "scale",
        help="plan time, poses and pairs tried and peak memory against the number of parts",
        description="Plan synthetic tasks of growing size (hub-K: K rings on the branches of a hub, "
        "K = 2..5; plate-N: N blocks on a tray) and the Fabrica built-ins, once per seed, each in a "
        "process of its own: solved plans, median and 90th-percentile plan time [s] (the planner's, "
        "without imports), poses and grasp pairs tried, and peak resident memory [MiB], to the "
        "terminal and to DIR/scale.md, DIR/scale.csv and (with matplotlib) DIR/scale.png.",
    )
    sc.add_argument(
        "--tasks",
        default=None,
        metavar="NAMES",
        help="comma-separated: hub-K, plate-N, built-in tasks or task files (default: hub-2..hub-5, "
        "plate-2..plate-10 in steps of 2, the four Fabrica tasks)",
    )
    sc.add_argument("--seeds", default="0-2", help="seeds, as 0-2 or 0,3,5 (default: 0-2)")
    _out_flag(sc)
    sc.add_argument("--quick", action="store_true", help="hub-2 and plate-2 at seed 0: to check the outputs")
    sc.set_defaults(func=handler)
    de = which.add_parser(
        "decompose",
        help="seconds spent decomposing the Fabrica meshes, on a first and a later run",
        description="Convex decomposition of the built-in fabrica-* tasks' meshes (what `dualasm "
        "init` decomposes from the Fabrica folders), each run from an empty process memory: a first "
        "run with an empty cache folder (shipped pieces read), the same without the shipped pieces "
        "(as for meshes the package does not know: CoACD, one process per core), and a later run "
        "reading the cache folder [s].",
    )
    de.add_argument(
        "--assemblies",
        default=None,
        metavar="NAMES",
        help="comma-separated fabrica-* tasks (default: all four)",
    )
    de.add_argument(
        "--known-only",
        action="store_true",
        help="skip the run without shipped pieces (about 80 s on 2 cores for all four)",
    )
    de.set_defaults(func=handler)
    pa = which.add_parser(
        "paper",
        help="the paper's experiments (its Tables 2 to 6) on rings and blocks, beside its figures",
        description="The experiments of the paper's section VI on rings (Set 1) and blocks (Set 2): time "
        "per stage (Table 2), the two selection orders (3), grasp counts x assembly positions (4), "
        "orientation sets with an exhaustive discovery rate (5), time per process (6), each beside the "
        "paper's figures, with the paper's inconsistencies named. Every plan is a cell of a sweep run in "
        "local processes (--workers) or on a Ray cluster (--ray); finished cells are kept in "
        "DIR/paper-cells.jsonl, so a sweep run again (after an interruption, say) does only the cells it "
        "lacks. Writes DIR/paper.md, DIR/paper.csv and DIR/paper-*.png. On 2 cores, --runs 3 --workers 2 "
        "took 15 minutes (1098 plans); the defaults take about an hour; --quick about a minute and a half.",
    )
    pa.add_argument("--runs", type=_count, default=10, help="seeds per setting (default: 10, as the paper)")
    pa.add_argument(
        "--quick",
        action="store_true",
        help="one seed, two grasp densities, two position counts, trial 3, two orientation sets at one "
        "position: to check the outputs",
    )
    _out_flag(pa)
    pa.add_argument(
        "--workers",
        type=_count,
        default=1,
        help="local processes planning at once (default: 1: each plan has the machine to itself)",
    )
    pa.add_argument(
        "--ray",
        metavar="ADDRESS",
        default=None,
        help="run the cells on the Ray cluster at ADDRESS (host:port, or auto) instead of locally; "
        "needs pip install 'dualasm[ray]'",
    )
    pa.add_argument(
        "--restart", action="store_true", help="forget the finished cells in DIR and run every one again"
    )
    pa.set_defaults(func=handler)
    pe = which.add_parser(
        "peers",
        help="dualasm against the libraries a user would pick: FK and IK (pinocchio), collision (coal), "
        "RRT (OMPL)",
        description="In one run, the same work by dualasm and by its peers on the same inputs: forward "
        "kinematics and IK against pinocchio loops, the fast collision check against coal's exact one "
        "per configuration, RRT-Connect against OMPL's RRTConnect and BiTRRT (where the installed OMPL "
        "has it) on held-part queries with and without the gravity constraint. Each measurement is "
        "repeated (--repeats, seeds counting up); medians, spreads (lowest to highest) and ratios, with "
        "the machine and versions, go to the terminal and to DIR/peers.md and DIR/peers.csv. Needs "
        "pinocchio: pip install 'dualasm[bench]'.",
    )
    _out_flag(pe)
    pe.add_argument("--repeats", type=_count, default=3, help="repeats of every measurement (default: 3)")
    pe.add_argument("--quick", action="store_true", help="small sizes: a minute, to check the outputs")
    _robot_flag(pe)
    pe.add_argument("--seed", type=_seed, default=0, help="seed of the first repeat (default: 0)")
    pe.set_defaults(func=handler)
    vf = which.add_parser(
        "verify",
        help="plans replayed in physics over seeds: verdicts, time to verify, simulated s per wall s",
        description="Plan each task once per seed and replay it in MuJoCo (as `dualasm verify`, default "
        "settings): the verdict, the worst drift of a placed part [mm], the replay's wall time and its "
        "simulated seconds per wall second. --controls also plans every seed without the gravity "
        "constraint: those replays should lose parts.",
    )
    vf.add_argument("--tasks", default="rings,blocks", help="comma-separated tasks (default: rings,blocks)")
    vf.add_argument("--seeds", default="0-9", help="seeds, as 0-9 or 0,3,5 (default: 0-9)")
    vf.add_argument("--controls", action="store_true", help="also plan without gravity (negative controls)")
    vf.set_defaults(func=handler)
    vw = which.add_parser(
        "view",
        help="the browser viewer playing a plan: scene updates/s and the page's frames/s",
        description="Serves a bundle (or a task planned first) in this process, loads the page in "
        "headless Chromium (software WebGL), plays the plan and counts the scene updates the server sends "
        "and the frames the page draws (requestAnimationFrame) per second.",
    )
    vw.add_argument("--task", default="blocks", help="built-in task or task file to plan (default: blocks)")
    vw.add_argument("--bundle", metavar="DIR", help="a bundle to play instead of planning --task")
    vw.add_argument("--seed", type=_seed, default=0, help="seed of the plan (default: 0)")
    vw.add_argument(
        "--seconds", type=_seconds, default=10.0, metavar="S", help="time to play [s] (default: 10)"
    )
    vw.add_argument(
        "--speed", type=_seconds, default=1.0, metavar="X", help="plan time per real time (default: 1)"
    )
    vw.add_argument(
        "--browser",
        default="/usr/bin/chromium",
        metavar="PATH",
        help="Chromium's executable (default: /usr/bin/chromium)",
    )
    vw.set_defaults(func=handler)


def run_bench(args: argparse.Namespace) -> int:
    console = Console()
    console.print(machine_report())
    if args.bench == "fk":
        from ..robot import Robot
        from ._fk import bench_fk

        robot = Robot.load(args.robot)
        r = bench_fk(robot, args.configs, args.runs, args.seed)
        console.print(
            f"fk on {robot.config.name} ({robot.dof} planned joints, {len(robot.links)} links), "
            f"{args.configs} configurations, seed {args.seed}, median of {args.runs} runs:\n"
            f"  dualasm batched  {r['ours']:>12,.0f} configs/s\n"
            f"  pinocchio loop   {r['pinocchio']:>12,.0f} configs/s\n"
            f"  ratio            {r['ratio']:>12.1f} x\n"
            f"  max |difference| {r['max_error']:.2e}"
        )
    elif args.bench == "ik":
        from ..robot import Robot
        from ._ik import bench_ik

        robot = Robot.load(args.robot)
        r = bench_ik(robot, args.targets, args.runs, args.seed, args.reference_targets)
        console.print(
            f"ik on {robot.config.name}, {args.targets} targets per arm (pinocchio loop: "
            f"{args.reference_targets}), seed {args.seed}, median of {args.runs} runs:"
        )
        for side in ("left", "right"):
            ratio = r[f"{side}_ours"] / r[f"{side}_pinocchio"]
            console.print(
                f"  {side:<5} dualasm batched {r[f'{side}_ours']:>9,.0f} solves/s, success "
                f"{r[f'{side}_ours_success']:.1%}\n"
                f"        pinocchio loop  {r[f'{side}_pinocchio']:>9,.0f} solves/s, success "
                f"{r[f'{side}_pinocchio_success']:.1%}   ratio {ratio:.0f} x"
            )
    elif args.bench == "cd":
        from ..robot import Robot
        from ._cd import bench_cd

        robot = Robot.load(args.robot)
        r = bench_cd(robot, args.task, args.configs, args.exact_configs, args.runs, args.seed)
        console.print(
            f"cd on {robot.config.name} in the {args.task} scene ({r['spheres']:.0f} spheres), "
            f"seed {args.seed}:\n"
            f"  fast checker   {r['fast']:>10,.0f} configs/s (median of {args.runs} runs of {args.configs})\n"
            f"  coal exact     {r['exact']:>10,.0f} configs/s ({args.exact_configs} configs)\n"
            f"  ratio          {r['ratio']:>10.0f} x\n"
            f"  false negatives {r['false_negatives']:.0f} of {args.exact_configs}; false positives "
            f"{r['false_positive_rate']:.1%} of the exactly free ({r['free']:.1%} free)"
        )
    elif args.bench == "grasps":
        from ._grasps import bench_grasps

        r = bench_grasps(args.task, args.runs, args.seed, args.exact_poses)
        console.print(f"grasps of {args.task}, median of {args.runs} runs:")
        for name, seconds in r["synthesis_s"].items():
            console.print(f"  synthesis {name:<8} {r['counts'][name]:>5} grasps in {seconds * 1e3:7.1f} ms")
        console.print(
            f"  hand checks near contact: {r['rate']:>12,.0f} hand poses/s vectorised, "
            f"{r['exact_rate']:,.0f}/s coal loop ({r['rate'] / r['exact_rate']:.0f} x)\n"
            f"  false negatives {r['false_negatives']} of {args.exact_poses}; false positives "
            f"{r['false_positive_rate']:.1%} of the free\n"
            f"  whole G-A space ({r['poses']} assembly poses): {r['space_checks']:,} hand poses in "
            f"{r['space_s']:.3f} s"
        )
    elif args.bench == "rrt":
        from ._rrt import bench_rrt

        rows = bench_rrt(args.tasks.split(","), args.queries, args.seed, args.time_limit)
        console.print(
            f"rrt: {args.queries} queries per setting, time limit {args.time_limit} s, seed {args.seed}"
        )
        for r in rows:
            ours, ompl = r["ours"], r["ompl"]
            console.print(
                f"  {r['label']:<26} ours {ours['success']:5.0%} median {ours['median_s'] * 1e3:7.1f} ms "
                f"p90 {ours['p90_s'] * 1e3:7.1f} ms | OMPL {ompl['success']:5.0%} median "
                f"{ompl['median_s'] * 1e3:7.1f} ms p90 {ompl['p90_s'] * 1e3:7.1f} ms | "
                f"{ompl['median_s'] / ours['median_s']:.1f} x"
            )
            if "rejected_raw" in r:
                console.print(
                    f"  {'':<26} samples breaking gravity: {r['rejected_raw']:.1%} uniform, "
                    f"{r['rejected_projected']:.1%} after projection"
                )
    elif args.bench == "plan":
        from ..cli import load_planned_task, plan_config
        from ._plan import bench_plan

        seeds = _seeds(args.seeds)
        targets = {"rings": 0.5, "blocks": 1.5}  # medians on a 2-core machine, busy or not
        for name in args.tasks.split(","):

            def show(seed, row, name=name):
                extra = f" check {row['check']}" if "check" in row else ""
                console.print(
                    f"  {name} seed {seed}: {row['status']} in {row['wall_s']:.2f} s on {row['threads']} "
                    f"thread{'s' if row['threads'] > 1 else ''}, plan {row['digest']}"
                    f"{extra} {row['reason']}"
                )

            task = load_planned_task(args, name)
            r = bench_plan(task, seeds, plan_config(args, task), args.check, show)
            target = f" (target {targets[name]:g} s)" if name in targets else ""
            console.print(
                f"plan {name}: {r['solved']}/{len(seeds)} solved, median {r['median_s']:.2f} s{target}, "
                f"p90 {r['p90_s']:.2f} s"
            )
            for label, per in (("step 1", r["first_median"]), ("later steps", r["later_median"])):
                console.print(f"  {label:<12} " + ", ".join(f"{k} {v:.3f} s" for k, v in per.items()))
    elif args.bench == "scale":
        from ._scale import DEFAULT_TASKS, QUICK_TASKS, bench_scale, check_names, summarise, write_scale

        names = list(QUICK_TASKS if args.quick else (args.tasks.split(",") if args.tasks else DEFAULT_TASKS))
        seeds = [0] if args.quick else _seeds(args.seeds)
        check_names(names)  # a bad name is an error now, not a row after minutes of planning

        def said(row) -> None:
            console.print(
                f"  {row.task} seed {row.seed}: {row.status} in {row.plan_s:.2f} s, {row.poses_tried} poses, "
                f"{row.pairs_tried} pairs, {row.peak_mib:.0f} MiB"
                + (f" ({row.reason})" if row.reason else "")
            )

        rows = bench_scale(names, seeds, progress=said)
        from rich.table import Table

        table = Table(
            "task",
            "steps",
            "solved",
            "median [s]",
            "p90 [s]",
            "poses",
            "pairs",
            "peak [MiB]",
            title=f"seeds {seeds[0]}..{seeds[-1]}, medians",
        )
        for s in summarise(rows):
            table.add_row(
                s["task"],
                str(s["steps"]),
                s["solved"],
                f"{s['median_s']:.2f}",
                f"{s['p90_s']:.2f}",
                f"{s['poses_tried']:.0f}",
                f"{s['pairs_tried']:.0f}",
                f"{s['peak_mib']:.0f}",
            )
        console.print(table)
        written = write_scale(rows, Path(args.out), machine_report())
        console.print("wrote " + ", ".join(str(p) for p in written))
    elif args.bench == "decompose":
        from ._decompose import ASSEMBLIES, bench_decompose, check_names

        names: list[str] = args.assemblies.split(",") if args.assemblies else list(ASSEMBLIES)
        check_names(names)
        with Console(stderr=True).status("decompose") as status:
            rows = bench_decompose(
                names, unknown=not args.known_only, progress=lambda text: status.update(f"decompose: {text}")
            )
        from rich.table import Table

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
            unknown = "-" if r["unknown_s"] is None else f"{r['unknown_s']:.2f}"
            table.add_row(
                r["assembly"],
                str(r["meshes"]),
                str(r["pieces"]),
                f"{r['first_s']:.2f}",
                unknown,
                f"{r['later_s']:.2f}",
            )
        console.print(table)
    elif args.bench == "peers":
        from ..robot import Robot
        from ._peers import bench_peers, number, write_peers

        with Console(stderr=True).status("peers") as status:
            rows = bench_peers(
                Robot.load(args.robot),
                repeats=args.repeats,
                quick=args.quick,
                seed=args.seed,
                progress=lambda text: status.update(f"peers: {text}"),
            )
        from rich.table import Table

        table = Table(
            "stage", "unit", "dualasm", "peer", "ratio", "note", title=f"{args.repeats} repeats, medians"
        )
        import statistics

        for r in rows:
            table.add_row(
                r.stage,
                r.unit,
                number(statistics.median(r.ours)),
                f"{r.peer_name} {number(statistics.median(r.peer))}",
                f"{r.ratio:.1f} x",
                r.note,
            )
        console.print(table)
        md, csv_file = write_peers(rows, Path(args.out), machine_report())
        console.print(f"wrote {md} and {csv_file}")
    elif args.bench == "paper":
        _run_paper(args, console)
    elif args.bench == "verify":
        from ..task import load_task
        from ._verify import bench_verify

        for name in args.tasks.split(","):

            def line(row, name=name):
                what = f"{name} seed {row['seed']}{'' if row['gravity'] else ' without gravity'}"
                if "verdict" not in row:
                    console.print(f"  {what}: {row['status']} {row['reason']}")
                    return
                console.print(
                    f"  {what}: {row['verdict']}, worst drift {row['worst_mm']:.1f} mm {row['left']}; "
                    f"{row['simulated_s']:.0f} s simulated in {row['wall_s']:.2f} s"
                )

            r = bench_verify(load_task(name), _seeds(args.seeds), controls=args.controls, progress=line)
            rows = r["rows"]
            kept = [x for x in rows if x["gravity"]]
            lost = [x for x in rows if not x["gravity"] and "verdict" in x]
            console.print(
                f"verify {name}: {sum(x.get('verdict') == 'passed' for x in kept)}/{len(kept)} plans pass, "
                f"median {r['median_wall_s']:.2f} s to verify a plan, {r['median_rate']:.1f} simulated s "
                "per wall s"
                + (
                    f"; without gravity {sum(x['verdict'] == 'failed' for x in lost)}/{len(lost)} replays "
                    "lose a part"
                    if args.controls
                    else ""
                )
            )
    elif args.bench == "view":
        import tempfile

        from ..plan import read_bundle
        from ._view import bench_view

        with tempfile.TemporaryDirectory() as tmp:
            folder = args.bundle or _planned(args.task, args.seed, Path(tmp) / "bundle")
            r = bench_view(read_bundle(folder), args.seconds, args.speed, args.browser)
        console.print(
            f"view {folder if args.bundle else f'{args.task} seed {args.seed}'}: {r['parts']} parts, "
            f"{r['waypoints']} waypoints; served in {r['served_s']:.2f} s, page loaded in "
            f"{r['loaded_s']:.2f} s\n  playing at {args.speed:g} x for {args.seconds:g} s: "
            f"{r['updates_per_s']:.1f} scene updates/s, page {r['playing_fps']:.1f} frames/s "
            f"(idle {r['idle_fps']:.1f})"
        )
    return 0


def _planned(task_name: str, seed: int, folder: Path) -> Path:
    """A bundle of ``task_name`` planned with ``seed`` in ``folder``."""
    from ..errors import DualasmError
    from ..plan import write_bundle
    from ..planner import plan_task
    from ..robot import Robot
    from ..task import load_task

    task = load_task(task_name)
    plan = plan_task(task, Robot.load(task.robot), seed=seed)
    if plan.status != "solved":
        raise DualasmError(f"{task_name} seed {seed} did not plan: {plan.reason}")
    write_bundle(plan, folder)
    return folder


def _run_paper(args: argparse.Namespace, console: Console) -> None:
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    from ._paper import PaperCells, PaperSizes
    from ._paper_tables import write_paper
    from ._sweep import Results, run_sweep, threads_per_worker

    out = Path(args.out)
    store = out / "paper-cells.jsonl"
    if args.restart and store.exists():
        store.unlink()
    sizes = PaperSizes.of(args.runs, args.quick)
    cells = PaperCells.build(sizes)
    results = Results(store)
    every = cells.all()
    keys = {c.key for c in every}
    todo = len(keys - set(results.done))
    where = f"on the Ray cluster at {args.ray}" if args.ray else f"in {args.workers} local process(es)"
    console.print(f"paper: {len(keys)} plans, {todo} to run {where} ({len(keys) - todo} already in {store})")
    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn())
    with Progress(*columns, console=console) as bar:
        job = bar.add_task("plans", total=todo)

        def done(cell, result) -> None:
            p = cell.params
            bar.update(job, advance=1, description=f"{p['task']} seed {p['seed']}: {result['status']}")

        run_sweep(every, results, workers=args.workers, ray_address=args.ray, progress=done)
    if args.ray:
        how = f"Plans ran as Ray tasks on the cluster at {args.ray}, one kernel thread each."
    else:
        threads = threads_per_worker(args.workers)
        how = f"Plans ran {args.workers} at a time in local processes, {threads} kernel thread(s) each."
    command = f"dualasm bench paper {'--quick' if args.quick else f'--runs {args.runs}'}"
    how += f" Made by `{command}`; {sizes.runs} seed(s) per setting."
    written = write_paper(cells, results, out, machine_report(), how)
    console.print("wrote " + ", ".join(str(p) for p in written))


def _seeds(text: str) -> list[int]:
    from ..errors import DualasmError

    try:
        if "-" in text:
            lo, hi = (int(v) for v in text.split("-"))
            return list(range(lo, hi + 1))
        return [int(v) for v in text.split(",")]
    except ValueError:
        raise DualasmError(f"--seeds {text!r}: expected a range like 0-9 or a list like 0,3,5") from None
