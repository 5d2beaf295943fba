"""A plan's segments as trajectories a controller takes: joint names, times from the segment's
start, positions and velocities, and the jaw openings during the segment."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..geometry import Array
from ..plan import Plan
from ..robot import ARMS


@dataclass(frozen=True, eq=False)
class SegmentTrajectory:
    name: str
    step: int
    kind: str
    start: float
    """Seconds from the start of the plan at the segment's first waypoint."""
    time_from_start: Array = field(repr=False)
    """``(m,)`` [s] from ``start``."""
    positions: Array = field(repr=False)
    """``(m, dof)`` [rad or m], in the order of the plan's ``robot.joints``."""
    velocities: Array = field(repr=False)
    """``(m, dof)`` [rad/s or m/s]: zero at the segment's ends (it starts and stops at rest),
    central differences between."""
    gripper: dict[str, float]
    """Per arm, the jaw opening [m] through the segment."""


def velocities(t: Array, q: Array) -> Array:
    """``(m, dof)``: central differences of ``q`` over ``t``, zero at the ends and where the time
    does not advance."""
    v = np.zeros_like(q)
    if len(q) > 2:
        dt = t[2:] - t[:-2]
        moving = dt > 0
        v[1:-1][moving] = (q[2:] - q[:-2])[moving] / dt[moving, None]
    return v


def trajectories(plan: Plan) -> list[SegmentTrajectory]:
    """One trajectory per segment of ``plan``, in order."""
    stroke = {side: plan.robot.arm(side).gripper.stroke for side in ARMS}
    out = []
    for seg in plan.segments:
        t0 = float(seg.times[0])
        opening = {side: float(seg.opening.get(side, stroke[side])) for side in ARMS}
        out.append(
            SegmentTrajectory(
                seg.name, seg.step, seg.kind, t0, seg.times - t0, seg.q, velocities(seg.times, seg.q), opening
            )
        )
    return out
