"""``dualasm bench verify``: plans replayed in physics over seeds: the verdicts, the time to
verify a plan and the simulated seconds per wall second; with ``controls``, the same seeds
planned without the gravity constraint, whose replays should lose parts."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from typing import NamedTuple

import numpy as np

from ..planner import PlanConfig, plan_task
from ..robot import Robot
from ..sim import replay
from ..task import Task


class VerifyRow(NamedTuple):
    """One plan, and its replay when it solved."""

    seed: int
    gravity: bool
    """Planned with the gravity constraint (without: a negative control)."""
    status: str
    reason: str
    verdict: str | None = None
    """``passed``, ``failed`` or ``unverifiable`` (``None``: not replayed)."""
    wall_s: float = float("nan")
    simulated_s: float = float("nan")
    worst_mm: float = float("nan")
    """The largest drift of a placed part from its seat."""
    left: str = ""
    """Which part left its seat first, and in which segment."""


class VerifyBenchResult(NamedTuple):
    task: str
    rows: list[VerifyRow]
    median_wall_s: float
    """Of the replays of the plans made with gravity ..."""
    median_rate: float
    """... and their simulated seconds per wall second."""


def bench_verify(
    task: Task,
    seeds: list[int],
    *,
    controls: bool = False,
    progress: Callable[[VerifyRow], None] | None = None,
) -> VerifyBenchResult:
    """Plan and replay ``task`` per seed (and without gravity when ``controls``)."""
    robot = Robot.load(task.robot)
    config = PlanConfig().for_task(task)
    rows = []
    for gravity in (True, False) if controls else (True,):
        for seed in seeds:
            plan = plan_task(task, robot, seed=seed, config=replace(config, gravity=gravity))
            row = VerifyRow(seed, gravity, plan.status, plan.reason)
            if plan.status == "solved":
                report, _ = replay(plan)
                first = report.first_failure
                row = row._replace(
                    verdict=report.verdict,
                    wall_s=report.wall_s,
                    simulated_s=report.simulated_s,
                    worst_mm=max(s.worst_mm for s in report.seats),
                    left=f"{first.part} in {first.left.segment}" if first and first.left else "",
                )
            rows.append(row)
            if progress is not None:
                progress(row)
    kept = [r for r in rows if r.gravity and r.verdict is not None]
    return VerifyBenchResult(
        task.name,
        rows,
        float(np.median([r.wall_s for r in kept])) if kept else float("nan"),
        float(np.median([r.simulated_s / r.wall_s for r in kept])) if kept else float("nan"),
    )
