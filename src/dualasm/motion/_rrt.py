"""RRT-Connect over any joint space, with injected functions (state check, sampling and an
optional projection onto a constraint), edges checked as one batch of interpolated states."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..collision import interpolate
from ..config import check_fields, config_error
from ..geometry import Array

#: A state check: configurations ``(n, d)`` -> ``(n,)`` codes, 0 = valid, k > 0 = failed the
#: k-th cause of its ``causes`` attribute (for example limits, collision, gravity).
Check = Callable[[Array], np.ndarray]


@dataclass(frozen=True)
class RrtConfig:
    step: float = 0.3
    """Longest extension [rad] (Euclidean in joint space)."""
    resolution: float = 0.02
    """Checked states on an edge are at most this far apart in every joint [rad]."""
    goal_bias: float = 0.05
    """Fraction of samples that are the other tree's root."""
    max_iterations: int = 20_000
    """Extensions per query at most: the bound of a query, the same on a quiet or a busy machine."""
    time_limit: float = 60.0
    """Wall time per query [s]: an outer guard only (the search's own limit shortens it when
    less is left)."""

    def __post_init__(self) -> None:
        check_fields(self, positive=("step", "resolution", "max_iterations", "time_limit"))
        if not 0.0 <= self.goal_bias <= 1.0:
            raise config_error("goal_bias", self.goal_bias, "a fraction in [0, 1]")


@dataclass(frozen=True, eq=False)
class RrtStats:
    iterations: int = 0
    nodes: int = 0
    samples: int = 0
    rejected: dict[str, int] = field(default_factory=dict)
    """Edges rejected, by the first cause that failed."""
    projections_failed: int = 0
    check_s: float = 0.0
    sample_s: float = 0.0
    total_s: float = 0.0


@dataclass(frozen=True, eq=False)
class PathResult:
    status: str
    """``"solved"`` or ``"failed"``."""
    reason: str
    path: Array = field(repr=False)
    """``(k, d)`` waypoints from start to goal (empty when failed); consecutive waypoints are
    joined by valid straight edges."""
    stats: RrtStats = field(default_factory=RrtStats)

    @property
    def solved(self) -> bool:
        return self.status == "solved"


class _Tree:
    def __init__(self, root: Array, capacity: int = 1024):
        self.q = np.empty((capacity, len(root)))
        self.parent = np.empty(capacity, dtype=np.int64)
        self.q[0], self.parent[0], self.n = root, -1, 1

    def add(self, q: Array, parent: int) -> int:
        if self.n == len(self.q):
            self.q = np.vstack([self.q, np.empty_like(self.q)])
            self.parent = np.concatenate([self.parent, np.empty_like(self.parent)])
        self.q[self.n], self.parent[self.n] = q, parent
        self.n += 1
        return self.n - 1

    def nearest(self, q: Array) -> int:
        return int(np.argmin(np.sum((self.q[: self.n] - q) ** 2, axis=1)))

    def branch(self, i: int) -> Array:
        out = []
        while i >= 0:
            out.append(self.q[i])
            i = int(self.parent[i])
        return np.array(out)


def edge_states(qa: Array, qb: Array, resolution: float) -> Array:
    """States after ``qa`` up to ``qb`` inclusive, successive ones at most ``resolution`` apart."""
    return interpolate(qa, qb, resolution)[1:]


class _Planner:
    def __init__(self, check: Check, causes: tuple[str, ...], project, config: RrtConfig):
        self.check, self.causes, self.project, self.config = check, causes, project, config
        self.rejected = dict.fromkeys(causes, 0)
        self.check_s = 0.0
        self.projections_failed = 0

    def edge_ok(self, qa: Array, qb: Array) -> bool:
        t = time.perf_counter()
        codes = self.check(edge_states(qa, qb, self.config.resolution))
        self.check_s += time.perf_counter() - t
        bad = np.flatnonzero(codes)
        if len(bad):
            self.rejected[self.causes[int(codes[bad[0]]) - 1]] += 1
            return False
        return True

    def steer(self, q_near: Array, target: Array) -> Array | None:
        d = target - q_near
        dist = float(np.linalg.norm(d))
        q_new = target if dist <= self.config.step else q_near + d * (self.config.step / dist)
        if self.project is not None and q_new is not target:
            q_proj = self.project(q_new)
            # a projection that lands far away would make a long edge: count it as failed
            if q_proj is None or np.linalg.norm(q_proj - q_near) > 2.0 * self.config.step:
                self.projections_failed += 1
                return None
            q_new = q_proj
        return q_new

    def extend(self, tree: _Tree, target: Array) -> tuple[str, int]:
        i = tree.nearest(target)
        q_new = self.steer(tree.q[i], target)
        if q_new is None or not self.edge_ok(tree.q[i], q_new):
            return "trapped", -1
        j = tree.add(q_new, i)
        return ("reached" if np.allclose(q_new, target) else "advanced"), j

    def connect(self, tree: _Tree, target: Array) -> tuple[str, int]:
        status, j, last = "advanced", -1, np.inf
        while status == "advanced":
            status, j = self.extend(tree, target)
            if status == "advanced":
                gap = float(np.linalg.norm(tree.q[j] - target))
                if gap >= last - 1e-9:  # a projection that stops making progress
                    return "trapped", j
                last = gap
        return status, j


def rrt_connect(
    start: Array,
    goal: Array,
    *,
    check: Check,
    sample: Callable[[np.random.Generator], Array],
    rng: np.random.Generator,
    config: RrtConfig = RrtConfig(),
    project: Callable[[Array], Array | None] | None = None,
) -> PathResult:
    """Bidirectional RRT-Connect from ``start`` to ``goal`` ``(d,)``.

    ``check`` validates batches of states (see :data:`Check`; its ``causes`` attribute names
    the failure codes), ``sample(rng)`` draws a state, and ``project(q)``, when given, moves a
    new state onto the constraint (or returns None) before its edge is checked.
    """
    clock = _Clock(time.perf_counter())
    causes = tuple(getattr(check, "causes", ("invalid",)))
    planner = _Planner(check, causes, project, config)
    start, goal = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
    codes = check(np.stack([start, goal]))
    for name, code in (("start", codes[0]), ("goal", codes[1])):
        if code:
            reason = f"{name} state invalid: {causes[int(code) - 1]}"
            return PathResult("failed", reason, np.zeros((0, len(start))), RrtStats(total_s=clock.elapsed()))
    a, b = _Tree(start), _Tree(goal)
    for it in range(1, config.max_iterations + 1):
        if clock.elapsed() > config.time_limit:
            return _result("failed", f"time limit {config.time_limit} s", None, (a, b), planner, it, clock)
        ts = time.perf_counter()
        target = b.q[0] if rng.random() < config.goal_bias else sample(rng)
        clock.sample_s += time.perf_counter() - ts
        clock.samples += 1
        status, j = planner.extend(a, target)
        if status != "trapped":
            status_b, k = planner.connect(b, a.q[j])
            if status_b == "reached":
                path = np.vstack([a.branch(j)[::-1], b.branch(k)[1:]])
                if not np.array_equal(path[0], start):  # the trees had swapped
                    path = path[::-1]
                return _result("solved", "", path, (a, b), planner, it, clock)
        a, b = b, a
    reason = f"no path in {config.max_iterations} iterations"
    return _result("failed", reason, None, (a, b), planner, config.max_iterations, clock)


@dataclass
class _Clock:
    """When a query started, and the samples it drew and the time they took."""

    t0: float
    samples: int = 0
    sample_s: float = 0.0

    def elapsed(self) -> float:
        return time.perf_counter() - self.t0


def _result(status, reason, path, trees, planner, iterations: int, clock: _Clock) -> PathResult:
    a, b = trees
    stats = RrtStats(
        iterations=iterations,
        nodes=a.n + b.n,
        samples=clock.samples,
        rejected=dict(planner.rejected),
        projections_failed=planner.projections_failed,
        check_s=planner.check_s,
        sample_s=clock.sample_s,
        total_s=clock.elapsed(),
    )
    if path is None:
        path = np.zeros((0, a.q.shape[1]))
    return PathResult(status, reason, path, stats)
