"""``dualasm bench rrt``: our RRT-Connect against OMPL's with the same state check on the same
queries (the holding arm carrying a task's base with its first part placed, with and without
the gravity constraint), plus the gravity rejection fraction of samples with and without
constraint-aware sampling."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..motion import RrtConfig, ompl_plan, rrt_connect
from ._queries import Queries, held_queries


def run_queries(
    queries: Queries, backend: str, config: RrtConfig, seed: int, planner: str = "RRTConnect"
) -> tuple[np.ndarray, np.ndarray]:
    """Each query planned by ``backend`` (``ours``, or ``ompl`` with its ``planner``): whether it
    was solved ``(n,) bool`` and its seconds ``(n,)``."""
    solved, times = [], []
    check = queries.check
    project = queries.gravity.project if queries.gravity is not None else None
    for i, (start, goal) in enumerate(zip(queries.starts, queries.goals, strict=True)):
        if backend == "ours":
            r = rrt_connect(
                start,
                goal,
                check=check,
                sample=check.sample,
                rng=np.random.default_rng(seed + i),
                config=config,
                project=project,
            )
        else:
            r = ompl_plan(
                start,
                goal,
                check=check,
                lower=check.lower,
                upper=check.upper,
                seed=seed + i,
                config=config,
                planner=planner,
            )
        solved.append(r.solved)
        times.append(r.stats.total_s)
    return np.array(solved), np.array(times)


def rejection_fractions(queries: Queries, n: int, seed: int) -> tuple[float, float]:
    """Fraction of uniform joint samples that break the gravity constraint, and of samples
    projected onto it that still do."""
    rng = np.random.default_rng(seed)
    g = queries.gravity
    assert g is not None, "rejection fractions need a gravity constraint"
    raw = np.array([queries.check.sample(rng) for _ in range(n)])
    projected = [g.project(q) for q in raw]
    after = np.array([q is None or not g.ok(q[None])[0] for q in projected])
    return float(1.0 - g.ok(raw).mean()), float(after.mean())


class Timings(NamedTuple):
    """One planner on a set of queries."""

    success: float
    """Share of the queries solved."""
    median_s: float
    """Of the solved ones [s] (NaN when none was)."""
    p90_s: float

    @classmethod
    def of(cls, solved: np.ndarray, times: np.ndarray) -> Timings:
        if not solved.any():
            return cls(float(solved.mean()), float("nan"), float("nan"))
        return cls(
            float(solved.mean()), float(np.median(times[solved])), float(np.percentile(times[solved], 90))
        )


class RrtRow(NamedTuple):
    label: str
    queries: int
    ours: Timings
    ompl: Timings
    rejected: tuple[float, float] | None = None
    """Under gravity: the share of uniform samples breaking it, and of projected ones."""


def bench_rrt(tasks: list[str], n: int, seed: int, time_limit: float) -> list[RrtRow]:
    """Ours and OMPL's RRT-Connect on ``n`` held-part queries per task, with gravity and without."""
    config = RrtConfig(time_limit=time_limit)
    rows = []
    for task in tasks:
        for gravity in (True, False):
            q = held_queries(task, n, seed, gravity=gravity)
            ours, ompl = (Timings.of(*run_queries(q, backend, config, seed)) for backend in ("ours", "ompl"))
            rejected = rejection_fractions(q, 2000, seed) if gravity else None
            rows.append(RrtRow(q.label, n, ours, ompl, rejected))
    return rows
