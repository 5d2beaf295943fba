"""A plan's segments as trajectories a controller takes: joint names, times from the segment's
start, positions and velocities, and the jaw openings during the segment."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..geometry import Array
from ..plan import Plan, Segment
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
    """``(m, dof)``: central differences of ``q`` over ``t`` (between the nearest waypoints at
    other times), zero at the ends and where the time does not advance."""
    v = np.zeros_like(q)
    if len(q) > 2:
        before = np.searchsorted(t, t, side="left") - 1
        after = np.searchsorted(t, t, side="right")
        inside = (before >= 0) & (after < len(t))
        b, a = before[inside], after[inside]
        v[inside] = (q[a] - q[b]) / (t[a] - t[b])[:, None]
    return v


def trajectories(plan: Plan) -> list[SegmentTrajectory]:
    """One trajectory per segment of ``plan``, in order. An arm's velocities are zero where it
    stands still and where its motion starts and stops (a segment starts and ends at rest, but
    for an arm that moves on into the next segment when the segment ends because the other arm's
    begins or ends)."""
    stroke = {side: plan.robot.arm(side).gripper.stroke for side in ARMS}
    segments = plan.segments
    every = velocities(np.concatenate([s.times for s in segments]), np.vstack([s.q for s in segments]))
    ends = np.cumsum([0] + [len(s.q) for s in segments])
    out = []
    for i, seg in enumerate(segments):
        t0 = float(seg.times[0])
        opening = {side: float(seg.opening.get(side, stroke[side])) for side in ARMS}
        out.append(
            SegmentTrajectory(
                seg.name,
                seg.step,
                seg.kind,
                t0,
                seg.times - t0,
                seg.q,
                _at_rest(plan, i, every[ends[i] : ends[i + 1]]),
                opening,
            )
        )
    return out


def _at_rest(plan: Plan, index: int, v: Array) -> Array:
    """``v`` with each arm's velocities zero where segment ``index`` does not move it, and at its
    ends unless the arm goes on in the same kind of motion in the segment next to it."""
    v = v.copy()
    robot, segments = plan.robot, plan.segments
    still = np.ones(robot.dof, dtype=bool)
    for arm in ARMS:
        cols = robot.arm_columns[arm]
        kind = _kind(segments[index], arm)
        if kind is None:
            continue
        still[cols] = False
        if index == 0 or _kind(segments[index - 1], arm) != kind:
            v[0, cols] = 0.0
        if index + 1 == len(segments) or _kind(segments[index + 1], arm) != kind:
            v[-1, cols] = 0.0
    v[:, still] = 0.0
    return v


def _kind(seg: Segment, arm: str) -> str | None:
    """What ``arm`` does in ``seg`` (None: it stands still)."""
    if seg.arm == arm:
        return seg.kind
    return seg.also
