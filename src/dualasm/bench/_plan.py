"""``dualasm bench plan``: the whole planner on built-in tasks over a range of seeds: solved
plans, median wall time, time per process (the first step and the later ones, as in the
paper's tables), and optionally every bundle re-checked with the exact checker."""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from ..plan import check_plan
from ..planner import PlanConfig, plan_task
from ..robot import Robot
from ..task import Task
from ..threads import fit_to_load


def bench_plan(
    task: Task,
    seeds: list[int],
    config: PlanConfig | None = None,
    check: bool = False,
    progress: Callable[[int, object], None] | None = None,
) -> dict:
    """Plan ``task`` once per seed (after one untimed warm-up plan, so compiled kernels are
    loaded); returns per-seed rows and medians."""
    robot = Robot.load(task.robot)
    plan_task(task, robot, seed=seeds[0], config=config)  # warm-up: kernels, caches
    rows = []
    for seed in seeds:
        threads = fit_to_load()  # as `dualasm plan` does: the cores other processes leave free
        t = time.perf_counter()
        plan = plan_task(task, robot, seed=seed, config=config)
        wall = time.perf_counter() - t
        row = {
            "seed": seed,
            "status": plan.status,
            "digest": plan.digest(),
            "reason": plan.reason,
            "wall_s": wall,
            "threads": threads,
            "first": dict(plan.stats.first_step),
            "later": dict(plan.stats.later_steps),
            "poses_tried": plan.stats.counts.poses_tried,
            "pairs_tried": plan.stats.counts.pairs_tried,
        }
        if check and plan.status == "solved":
            report = check_plan(plan)
            row["check"] = "ok" if report.ok else f"{len(report.findings)} findings"
        rows.append(row)
        if progress is not None:
            progress(seed, row)
    walls = np.array([r["wall_s"] for r in rows])
    solved = [r for r in rows if r["status"] == "solved"]
    keys = rows[0]["first"].keys()
    return {
        "task": task.name,
        "rows": rows,
        "solved": len(solved),
        "median_s": float(np.median(walls)),
        "p90_s": float(np.percentile(walls, 90)),
        "first_median": {k: float(np.median([r["first"][k] for r in rows])) for k in keys},
        "later_median": {k: float(np.median([r["later"][k] for r in rows])) for k in keys},
    }
