"""``dualasm bench rrt``: our RRT-Connect against OMPL's with the same state check on the same
queries (the holding arm carrying a task's base with its first part placed, with and without
the gravity constraint), plus the gravity rejection fraction of samples with and without
constraint-aware sampling."""

from __future__ import annotations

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


def bench_rrt(tasks: list[str], n: int, seed: int, time_limit: float) -> list[dict]:
    config = RrtConfig(time_limit=time_limit)
    rows = []
    for task in tasks:
        for gravity in (True, False):
            q = held_queries(task, n, seed, gravity=gravity)
            row = {"label": q.label, "queries": n}
            for backend in ("ours", "ompl"):
                solved, times = run_queries(q, backend, config, seed)
                row[backend] = {
                    "success": float(solved.mean()),
                    "median_s": float(np.median(times[solved])) if solved.any() else float("nan"),
                    "p90_s": float(np.percentile(times[solved], 90)) if solved.any() else float("nan"),
                }
            if gravity:
                row["rejected_raw"], row["rejected_projected"] = rejection_fractions(q, 2000, seed)
            rows.append(row)
    return rows
