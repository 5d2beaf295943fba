"""Plan a built-in task end to end with the library planner (the `dualasm plan` command is still to
come) and print, per seed, the status, the reason of a failure and the wall time.

    python examples/06_full_plan.py rings 0 1 2 3 4
"""

import sys
import time

from dualasm.planner import plan_task
from dualasm.robot import Robot
from dualasm.task import load_task

task_name, seeds = sys.argv[1] if len(sys.argv) > 1 else "rings", [int(s) for s in sys.argv[2:]] or [0]
task = load_task(task_name)
robot = Robot.load(task.robot)
for seed in seeds:
    t = time.perf_counter()
    plan = plan_task(task, robot, seed=seed)
    wall = time.perf_counter() - t
    motion = plan.segments[-1].t[-1] if plan.segments else 0.0
    process = ", ".join(f"{k} {v:.2f}" for k, v in plan.stats["process_s"].items())
    print(f"{task_name} seed {seed}: {plan.status} {plan.reason} in {wall:.2f} s "  # noqa: T201
          f"({len(plan.segments)} segments, {motion:.1f} s of motion; {process})")
