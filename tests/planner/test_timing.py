"""A solved plan's timing: time-optimal by default (the same waypoints as stopping at every
stretch, sooner), slowed where the held sub-assembly's loose parts would feel gravity past
their thresholds, and judged by the check (speed limits, felt gravity)."""

from dataclasses import replace

import numpy as np
import pytest

from dualasm.plan import check_plan
from dualasm.planner import PlanConfig, plan_task
from dualasm.planner._timing import _chained, steadied
from dualasm.task import load_task


def _rings(nextage, **settings):
    task = load_task("rings")
    return plan_task(task, nextage, seed=0, config=PlanConfig(both_arms=False, **settings).for_task(task))


@pytest.fixture(scope="module")
def rings(nextage):
    """Rings planned one arm at a time (so that segments compare one to one)."""
    return _rings(nextage)


def _sped_up(plan, k: int, factor: float):
    segments = list(plan.segments)
    s = segments[k]
    segments[k] = s.timed(s.times[0] + (s.times - s.times[0]) * factor, s.q)
    return replace(plan, segments=tuple(_chained(segments)))


def test_optimal_timing_is_sooner_on_the_same_path(rings, nextage):
    rest = _rings(nextage, timing="rest")
    assert [s.name for s in rest.segments] == [s.name for s in rings.segments]
    assert all(np.array_equal(a.q, b.q) for a, b in zip(rest.segments, rings.segments, strict=True))
    assert rings.duration < 0.8 * rest.duration
    assert check_plan(rest, collisions=False).ok and check_plan(rings, collisions=False).ok


def _tightened(plan, k: int):
    """``plan`` with the threshold of step 1's part between the least angle it makes with
    gravity standing still in segment ``k`` and the least with the gravity it feels there."""
    static = min(p.angle_deg.min() for p in plan.loose(plan.carried(plan.segments[k])))
    felt = min(p.angle_deg.min() for p in plan.felt_loose(k))
    assert felt < static - 0.1  # hurried, the hand tips the gravity the part feels
    steps = tuple(
        replace(s, threshold_deg=(static + felt) / 2) if i == 0 else s for i, s in enumerate(plan.task.steps)
    )
    return replace(plan, task=replace(plan.task, steps=steps, free=None))


def _hurried(plan):
    """A segment that moves the sub-assembly with a loose part on it, and the plan with it sped
    up (10x, or more) until the hand tips the gravity that part feels below the least angle it
    makes standing still."""
    base = plan.task.base.name
    for k, s in enumerate(plan.segments):
        if base not in s.attached[s.arm] or not plan.loose(plan.carried(s)) or len(s.q) <= 10:
            continue
        static = min(p.angle_deg.min() for p in plan.loose(plan.carried(s)))
        for factor in (0.1, 0.05, 0.02):
            hurried = _sped_up(plan, k, factor)
            if min(p.angle_deg.min() for p in hurried.felt_loose(k)) < static - 0.1:
                return k, hurried
    raise AssertionError("no carry of the sub-assembly tips its loose parts when hurried")


def test_a_hurried_sub_assembly_is_slowed_until_its_parts_stay(rings):
    k, hurried = _hurried(rings)
    report = check_plan(hurried, collisions=False)
    assert report.failed("time") and "velocity limit" in report.failed("time")[0].message
    tight = _tightened(hurried, k)
    assert not all(np.all(p.angle_deg > p.threshold_deg) for p in tight.felt_loose(k))
    calm = steadied(tight)
    duration = lambda plan: plan.segments[k].times[-1] - plan.segments[k].times[0]  # noqa: E731
    assert duration(calm) > duration(tight)
    assert all(np.all(p.angle_deg > p.threshold_deg) for p in calm.felt_loose(k))
    assert steadied(rings) is rings  # the planner's own timing needed no slowing


def test_a_plan_made_without_gravity_is_timed_as_fast(rings, nextage):
    """Its loose parts are past their thresholds standing still: no slowing helps, none is done."""
    loose = _rings(nextage, gravity=False)
    assert loose.status == "solved"
    assert loose.duration < 1.5 * rings.duration
