"""OMPL's planners behind the same interface as :func:`rrt_connect`: the same state check
(called one state at a time, as OMPL does) and edges checked at the same resolution."""

from __future__ import annotations

import time

import numpy as np

from ..errors import DualasmError
from ..geometry import Array
from ._rrt import Check, PathResult, RrtConfig, RrtStats

PLANNERS = ("RRTConnect", "RRT", "BiTRRT", "KPIECE1", "PRM")


def ompl_has(planner: str) -> bool:
    """Whether the installed OMPL's Python bindings have ``planner`` (the ompl 2.0 wheel lacks
    BiTRRT)."""
    try:
        from ompl import geometric as og
    except ImportError:
        return False
    return hasattr(og, planner)


def _ompl(planner: str):
    """OMPL's ``base``, ``geometric`` and ``util``, with ``planner`` among its planners."""
    try:
        from ompl import base as ob
        from ompl import geometric as og
        from ompl import util as ou
    except ImportError:
        raise DualasmError("the OMPL backend needs the ompl package: pip install ompl") from None
    if planner not in PLANNERS:
        from ..errors import did_you_mean

        raise DualasmError(f"planner {planner!r} is unknown; {did_you_mean(planner, PLANNERS)}")
    if not hasattr(og, planner):
        have = ", ".join(p for p in PLANNERS if hasattr(og, p))
        raise DualasmError(
            f"planner {planner!r}: the installed OMPL's Python bindings lack it; expected one of {have}"
        )
    return ob, og, ou


def _space_information(ob, check: Check, lower: Array, upper: Array, config: RrtConfig, counts: dict):
    """The box ``lower..upper`` with ``check`` as its state validity (one state at a time,
    counted in ``counts``) and edges checked at least as densely as ours; and the space and the
    checker, for the caller to keep alive while it plans."""
    d = len(lower)
    space = ob.RealVectorStateSpace(d)
    bounds = ob.RealVectorBounds(d)
    for i in range(d):
        bounds.setLow(i, float(lower[i]))
        bounds.setHigh(i, float(upper[i]))
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    buffer = np.empty((1, d))

    def valid(state) -> bool:
        ts = time.perf_counter()
        for i in range(d):
            buffer[0, i] = state[i]
        ok = check(buffer)[0] == 0
        counts["checks"] += 1
        counts["check_s"] += time.perf_counter() - ts
        return bool(ok)

    si.setStateValidityChecker(valid)
    # OMPL steps edges by a fraction of the space's extent, in the L2 norm: at most our
    # per-joint resolution, so it checks at least as densely
    si.setStateValidityCheckingResolution(config.resolution / space.getMaximumExtent())
    si.setup()
    return si, (space, valid)


def ompl_plan(
    start: Array,
    goal: Array,
    *,
    check: Check,
    lower: Array,
    upper: Array,
    seed: int,
    config: RrtConfig | None = None,
    planner: str = "RRTConnect",
) -> PathResult:
    """Plan with OMPL's ``planner`` (see :data:`PLANNERS`) in the box ``lower..upper``."""
    ob, og, ou = _ompl(planner)
    config = config or RrtConfig()
    t0 = time.perf_counter()
    ou.setLogLevel(ou.LOG_NONE)
    ou.RNG.setSeed(int(seed) + 1)  # OMPL reads 0 as "no seed"
    d = len(start)
    counts = {"checks": 0, "check_s": 0.0}
    si, _alive = _space_information(ob, check, lower, upper, config, counts)
    s, g = si.allocState(), si.allocState()
    for i in range(d):
        s[i], g[i] = float(start[i]), float(goal[i])  # pyright: ignore[reportIndexIssue]
    pdef = ob.ProblemDefinition(si)
    pdef.setStartAndGoalStates(s, g)
    p = getattr(og, planner)(si)
    if hasattr(p, "setRange"):
        p.setRange(config.step)
    p.setProblemDefinition(pdef)
    p.setup()
    # bounded by a count as well as by the clock: about max_iterations extensions' worth of state
    # checks, so a loaded machine stops the same query at the same place
    budget = config.max_iterations * max(1, round(config.step / config.resolution))
    stop = ob.plannerOrTerminationCondition(
        ob.timedPlannerTerminationCondition(float(config.time_limit)),
        ob.PlannerTerminationCondition(lambda: counts["checks"] >= budget),
    )
    solved = p.solve(stop)
    exact = bool(solved) and pdef.hasExactSolution()
    stats = RrtStats(samples=counts["checks"], check_s=counts["check_s"], total_s=time.perf_counter() - t0)
    if not exact:
        return PathResult("failed", f"OMPL {planner}: {solved}", np.zeros((0, d)), stats)
    path = pdef.getSolutionPath()
    states = path.getState, path.getStateCount  # pyright: ignore[reportAttributeAccessIssue]
    q = np.array([[states[0](k)[i] for i in range(d)] for k in range(states[1]())])
    return PathResult("solved", "", q, stats)
