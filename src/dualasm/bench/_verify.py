"""``dualasm bench verify``: plans replayed in physics over seeds: the verdicts, the time to
verify a plan and the simulated seconds per wall second; with ``controls``, the same seeds
planned without the gravity constraint, whose replays should lose parts."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import numpy as np

from ..planner import PlanConfig, plan_task
from ..robot import Robot
from ..sim import replay
from ..task import Task


def bench_verify(
    task: Task,
    seeds: list[int],
    *,
    controls: bool = False,
    progress: Callable[[dict], None] | None = None,
) -> dict:
    """Plan and replay ``task`` per seed (and without gravity when ``controls``)."""
    robot = Robot.load(task.robot)
    config = PlanConfig().for_task(task)
    rows = []
    for gravity in (True, False) if controls else (True,):
        for seed in seeds:
            plan = plan_task(task, robot, seed=seed, config=replace(config, gravity=gravity))
            row: dict = {"seed": seed, "gravity": gravity, "status": plan.status, "reason": plan.reason}
            if plan.status == "solved":
                report, _ = replay(plan)
                first = report.first_failure
                row.update(
                    verdict=report.verdict,
                    wall_s=report.wall_s,
                    simulated_s=report.simulated_s,
                    worst_mm=max(s.worst_mm for s in report.seats),
                    left=f"{first.part} in {first.left.segment}" if first and first.left else "",
                )
            rows.append(row)
            if progress is not None:
                progress(row)
    kept = [r for r in rows if r["gravity"] and "verdict" in r]
    return {
        "task": task.name,
        "rows": rows,
        "median_wall_s": float(np.median([r["wall_s"] for r in kept])) if kept else float("nan"),
        "median_rate": float(np.median([r["simulated_s"] / r["wall_s"] for r in kept]))
        if kept
        else float("nan"),
    }
