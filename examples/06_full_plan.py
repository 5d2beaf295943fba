"""The whole planner from the library: plan a built-in task for several seeds in one process,
re-check each plan in memory with the exact checker (what `dualasm plan` and `dualasm check` do;
``dualasm.plan.write_bundle(plan, folder)`` writes its bundle):

    python examples/06_full_plan.py rings 0 1 2 3 4
"""

import sys
import time

from dualasm.plan import check_plan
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
    report = check_plan(plan)
    motion = plan.duration
    process = ", ".join(f"{k} {v:.2f}" for k, v in plan.stats.process_s.items())
    check = "check ok" if report.ok else f"check: {report.findings[0].check} at {report.findings[0].where}"
    print(
        f"{task_name} seed {seed}: {plan.status} {plan.reason} in {wall:.2f} s, {check} "
        f"({len(plan.segments)} segments, {motion:.1f} s of motion; {process})"
    )
