"""The motion of a solved plan, timed: each segment's path the fastest the limits allow (or to
rest at every stretch's end), then slowed where a loose part on the held sub-assembly would
feel gravity tilted past its threshold by the hand's acceleration."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..motion import time_optimal, time_path
from ..plan import Plan, Segment
from ..robot import Robot
from ._config import PlanConfig
from ._context import other_arm
from ._state import Motion

#: A segment whose loose parts feel gravity past their thresholds is timed this much slower
#: (its accelerations a quarter), up to :data:`SLOWDOWNS` times.
SLOWER = 2.0
SLOWDOWNS = 8


def timed_segments(motion: Motion, robot: Robot, config: PlanConfig) -> list[Segment]:
    """The segments of ``motion`` timed one after another (waypoints at most
    ``config.max_joint_step`` apart)."""
    paths = [s.q for s in motion.segments]
    if config.timing == "rest":
        timed = [time_path(q, robot.velocity, config.acceleration, config.max_joint_step) for q in paths]
    else:
        timed = time_optimal(paths, robot.velocity, config.acceleration, config.max_joint_step)
    return _chained([s.timed(t, q) for s, (t, q) in zip(motion.segments, timed, strict=True)])


def steadied(plan: Plan) -> Plan:
    """``plan`` with each segment that moves the sub-assembly slowed (times stretched by
    :data:`SLOWER`, up to :data:`SLOWDOWNS` times) until every loose part on it feels gravity
    beyond its threshold at every waypoint, where the static angles are (by the planner's
    constraint; not in a plan made without it)."""
    base = plan.task.base.name
    for k in range(len(plan.segments)):
        seg = plan.segments[k]
        moving = {seg.arm} | ({other_arm(seg.arm)} if seg.also else set())
        if not any(base in seg.attached[arm] for arm in moving):
            continue  # the hand holding the sub-assembly stands still
        if not all(np.all(p.angle_deg > p.threshold_deg) for p in plan.loose(plan.carried(seg))):
            continue  # past the threshold standing still (planned without gravity): no timing helps
        for _ in range(SLOWDOWNS):
            if all(np.all(p.angle_deg > p.threshold_deg) for p in plan.felt_loose(k)):
                break
            segments = list(plan.segments)
            t0 = seg.times[0]
            segments[k] = seg.timed(t0 + (seg.times - t0) * SLOWER, seg.q)
            plan = replace(plan, segments=tuple(_chained(segments)))
            seg = plan.segments[k]
    return plan


def _chained(segments: list[Segment]) -> list[Segment]:
    """The segments with their times moved so that each starts where the one before ends."""
    out, t_end = [], 0.0
    for s in segments:
        out.append(s.timed(s.times - s.times[0] + t_end, s.q))
        t_end = float(out[-1].times[-1])
    return out
