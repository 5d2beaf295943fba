"""The whole planner from the library: plan a built-in task for several seeds in one process,
write each plan's bundle and re-check it with the exact checker (what `dualasm plan` and
`dualasm check` do):

    python examples/06_full_plan.py rings 0 1 2 3 4
"""

import sys
import tempfile
import time

from dualasm.plan import check_bundle, read_bundle, write_bundle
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
    with tempfile.TemporaryDirectory() as folder:
        write_bundle(plan, folder)
        report = check_bundle(read_bundle(folder))
    motion = plan.segments[-1].t[-1] if plan.segments else 0.0
    process = ", ".join(f"{k} {v:.2f}" for k, v in plan.stats["process_s"].items())
    check = "check ok" if report.ok else f"check: {report.findings[0].check} at {report.findings[0].where}"
    print(
        f"{task_name} seed {seed}: {plan.status} {plan.reason} in {wall:.2f} s, {check} "
        f"({len(plan.segments)} segments, {motion:.1f} s of motion; {process})"
    )
