"""The same seed gives the same plan on a quiet and on a busy machine: every search and motion
query is bounded by counts, the clock only by outer guards that a plan does not reach."""

import subprocess
import sys

from dualasm.plan import plan_json
from dualasm.planner import plan_task
from dualasm.task import load_task


def _without_timing(plan) -> dict:
    data = plan_json(plan)
    del data["stats"]
    return data


def test_the_same_plan_under_cpu_load(nextage):
    task = load_task("blocks")  # 175 deg, two rounds: the RRT and the search both work hard
    quiet = plan_task(task, nextage, seed=2)
    assert quiet.status == "solved", quiet.reason
    burners = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(2)]  # both cores
    try:
        busy = plan_task(task, nextage, seed=2)
    finally:
        for p in burners:
            p.kill()
            p.wait()
    assert busy.digest() == quiet.digest()
    assert _without_timing(busy) == _without_timing(quiet)  # plan.json but its timing stats
