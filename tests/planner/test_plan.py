import numpy as np

from dualasm.planner import PlanConfig, plan_task
from dualasm.task import load_task


def test_peg_is_planned_end_to_end(nextage):
    plan = plan_task(load_task("peg"), nextage, seed=0)
    assert plan.status == "solved", plan.reason
    kinds = [s.segment.kind for s in plan.segments]
    assert kinds[:5] == ["transit", "approach", "grasp", "lift", "transfer"]
    assert {"insert", "release", "retreat"} <= set(kinds)
    q = np.vstack([s.q for s in plan.segments])
    t = np.concatenate([s.t for s in plan.segments])
    # continuous across segments, within limits, time never runs backwards
    for a, b in zip(plan.segments[:-1], plan.segments[1:], strict=True):
        assert np.allclose(a.q[-1], b.q[0]) and np.isclose(a.t[-1], b.t[0])
    assert np.abs(np.diff(q, axis=0)).max() <= PlanConfig().max_joint_step + 1e-9
    assert np.all(np.diff(t) >= 0)
    assert np.all(q >= nextage.lower - 1e-9) and np.all(q <= nextage.upper + 1e-9)
    # the inserted peg ends up held by the holding hand at its assembled pose relative to the slot
    last = plan.segments[-1].segment
    holder = plan.choices[0].holding_arm
    T_tcp = last.attached[holder]
    T_slot_peg = np.linalg.inv(T_tcp["slot"]) @ T_tcp["peg"]
    assert np.allclose(T_slot_peg, plan.task.T_asm_part("peg"), atol=2e-3)
    assert plan.stats["process_s"]["rrt"] > 0


def test_same_seed_same_plan(nextage):
    a = plan_task(load_task("peg"), nextage, seed=3)
    b = plan_task(load_task("peg"), nextage, seed=3)
    assert a.status == b.status == "solved"
    assert all(np.array_equal(x.q, y.q) for x, y in zip(a.segments, b.segments, strict=True))


def test_an_unplannable_task_ends_with_a_reason(nextage, write_task):
    path = write_task(("removal = [0.0, 0.0, 1.0]", "removal = [0.0, 0.0, 1.0]\nthreshold_deg = 180.0"))
    plan = plan_task(load_task(path), nextage, seed=0)
    assert plan.status == "failed" and plan.reason and not plan.segments
