"""The ``dualasm bench`` subcommands."""

from __future__ import annotations

import argparse

from rich.console import Console

from ._machine import machine_report


def add_bench_parser(sub, handler) -> None:
    bench = sub.add_parser("bench", help="benchmarks (speed against reference libraries)")
    which = bench.add_subparsers(dest="bench", required=True, metavar="BENCH")
    fk = which.add_parser(
        "fk",
        help="batched forward kinematics vs a per-configuration pinocchio loop",
        description="Configurations/s of dualasm's batched FK (every link's world pose) "
        "against a pinocchio loop producing the same output, on the same URDF.",
    )
    fk.add_argument(
        "--robot", default="nextage", help="built-in robot or robot config file (default: nextage)"
    )
    fk.add_argument("--configs", type=int, default=10_000, help="configurations per batch (default: 10000)")
    fk.add_argument("--runs", type=int, default=7, help="timed runs; the median is reported (default: 7)")
    fk.add_argument("--seed", type=int, default=0, help="seed of the random configurations (default: 0)")
    fk.set_defaults(func=handler)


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
    return 0
