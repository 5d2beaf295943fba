from dataclasses import replace

import numpy as np
import pytest

from dualasm.errors import DualasmError
from dualasm.planner import PlanConfig, plan_task
from dualasm.task import load_task


def test_rings_is_planned_end_to_end(nextage):
    plan = plan_task(load_task("rings"), nextage, seed=0)
    assert plan.status == "solved", plan.reason
    kinds = [s.kind for s in plan.segments]
    holder = plan.steps[0].holding_arm
    # what the holding arm does, segment by segment (both arms move at once: one motion of an
    # arm may span several segments)
    doing = [s.kind if s.arm == holder else s.also for s in plan.segments]
    doing = [k for i, k in enumerate(doing) if k is not None and (i == 0 or k != doing[i - 1])]
    assert doing[:5] == ["transit", "approach", "grasp", "lift", "transfer"]
    assert {"insert", "release", "retreat"} <= set(kinds)
    q = np.vstack([s.q for s in plan.segments])
    t = np.concatenate([s.t for s in plan.segments])
    # continuous across segments, within limits, time never runs backwards
    for a, b in zip(plan.segments[:-1], plan.segments[1:], strict=True):
        assert np.allclose(a.q[-1], b.q[0]) and np.isclose(a.t[-1], b.t[0])
    assert np.abs(np.diff(q, axis=0)).max() <= PlanConfig().max_joint_step + 1e-9
    assert np.all(np.diff(t) >= 0)
    assert np.all(q >= nextage.lower - 1e-9) and np.all(q <= nextage.upper + 1e-9)
    # both rings end up held by the holding hand at their assembled poses relative to the base
    last = plan.segments[-1]
    T_tcp = last.attached[holder]
    for ring in ("ring1", "ring2"):
        T_base_ring = np.linalg.inv(T_tcp["base"]) @ T_tcp[ring]
        assert np.allclose(T_base_ring, plan.task.T_asm_part(ring), atol=1e-4)
    # step 2 moves the base with ring1 on it under the gravity constraint
    assert any(s.gravity is not None for s in plan.segments if s.step == 2)
    assert plan.stats.process_s["rrt"] > 0


def test_same_seed_same_plan(nextage):
    a = plan_task(load_task("rings"), nextage, seed=1)
    b = plan_task(load_task("rings"), nextage, seed=1)
    assert a.status == b.status == "solved"
    assert all(np.array_equal(x.q, y.q) for x, y in zip(a.segments, b.segments, strict=True))


def test_an_unplannable_task_ends_with_a_reason(nextage, write_task):
    path = write_task(("removal = [0.0, 0.0, 1.0]", "removal = [0.0, 0.0, 1.0]\nthreshold_deg = 180.0"))
    plan = plan_task(load_task(path), nextage, seed=0)
    assert plan.status == "failed" and plan.reason and not plan.segments


def test_every_waypoint_keeps_placed_rings_seated(nextage):
    plan = plan_task(load_task("rings"), nextage, seed=0)
    holder = plan.steps[0].holding_arm
    ring1 = plan.task.steps[0]
    for s in plan.segments:
        if s.step < 2 or "ring1" not in s.attached[holder]:
            continue
        # ring1 is on the base: at every waypoint its removal direction points above the horizon
        T_base = nextage.tcp(s.q, holder) @ s.attached[holder]["base"]
        up = (T_base[:, :3, :3] @ ring1.removal)[:, 2]
        assert np.all(up > 0.0), s.name


def test_the_plumbers_block_plans_and_passes_check(nextage, tmp_path):
    """A Fabrica assembly as `dualasm init` made it, every free direction kept from gravity
    (its base stands 145 mm tall, out from under the arms, and its insert slides 71 mm into the
    base, where most hands holding it would pass through the base): planned, the bundle passes
    the exact re-check, and in physics every part stays seated (planned with one removal
    direction per part, the insert fell out of its bore as the hand let go)."""
    from dualasm.plan import check_plan, read_bundle, write_bundle
    from dualasm.sim import replay

    plan = plan_task(load_task("fabrica-plumbers-block"), nextage, seed=0)
    assert plan.status == "solved", plan.reason
    write_bundle(plan, tmp_path)
    report = check_plan(read_bundle(tmp_path))
    assert report.ok, report.findings
    assert report.checked["final poses"] == 4
    kept, _ = replay(plan)
    assert kept.verdict == "passed", [(seat.part, seat.status) for seat in kept.seats]


def test_a_part_under_the_arm_at_home_is_refused_naming_it_and_the_link(nextage, write_task):
    from dualasm.errors import DualasmError

    path = write_task(  # a 16 cm tall block under the right arm's hand at home
        ('builder = "block"\n', 'builder = "block"\nparams = { size = [0.03, 0.03, 0.16] }\n'),
        ("[0.30, -0.15, 0.0]", "[0.33, -0.20, 0.0]"),
    )
    with pytest.raises(DualasmError, match=r"parts\[1\]\.start: block .* runs into the robot's RARM"):
        plan_task(load_task(path), nextage, seed=0)


def test_step_one_keeps_to_the_poses_it_is_given(nextage):
    task = load_task("rings")
    free = plan_task(task, nextage, seed=0)
    assert free.status == "solved", free.reason
    chosen = free.steps[0]
    assert chosen is not None
    setting_poses = free.stats.counts.assembly_poses
    # another pose the gravity filter keeps for step 1: the plan must use it, or fail
    from dualasm.space import AssemblySpace

    allowed = AssemblySpace.for_task(task, PlanConfig().for_task(task).space).for_step(task, 1)
    other = int(next(p for p in allowed if p != chosen.pose))
    config = PlanConfig().for_task(task)
    # a hand holds step 1 (the table, which uses no assembly pose, is not what this asks)
    forced = replace(config, table=False, select=replace(config.select, first_poses=(other,)))
    plan = plan_task(task, nextage, seed=0, config=forced)
    if plan.status == "solved":
        assert plan.steps[0].pose == other
    else:
        assert "step 1" in plan.reason
    # a pose the filter rejects leaves step 1 nothing, and the reason says so
    rejected = int(np.setdiff1d(np.arange(setting_poses), allowed)[0])
    none = replace(config, table=False, select=replace(config.select, first_poses=(rejected,)))
    plan = plan_task(task, nextage, seed=0, config=none)
    assert plan.status == "failed" and "step 1 may use" in plan.reason and str(rejected) in plan.reason
    with pytest.raises(DualasmError, match="indices 0 to"):
        plan_task(
            task,
            nextage,
            seed=0,
            config=replace(config, select=replace(config.select, first_poses=(setting_poses,))),
        )


def test_order_one_pairs_one_holding_grasp_with_many_order_two_many_with_many(nextage):
    task = load_task("rings")
    config = PlanConfig().for_task(task)
    used = {}
    for order in (1, 2):
        plan = plan_task(
            task, nextage, seed=0, config=replace(config, select=replace(config.select, order=order))
        )
        assert plan.status == "solved", plan.reason
        used[order] = plan.steps[0].counts.chosen_from
    assert used[1][0] == 1 and used[1][1] >= 1
    assert used[2][0] > 1 and used[2][1] >= 1


def _after_ring1(nextage):
    """Rings planned one arm at a time: the inserting arm's segments, its joint columns and its
    segment after it backed off ring1."""
    from dualasm.plan import Kind

    task = load_task("rings")
    plan = plan_task(task, nextage, seed=0, config=PlanConfig(both_arms=False).for_task(task))
    assert plan.status == "solved", plan.reason
    adder = "right" if plan.steps[0].holding_arm == "left" else "left"
    moves = [s for s in plan.segments if s.arm == adder]
    after = moves[[(s.step, s.kind) for s in moves].index((1, Kind.RETREAT)) + 1]
    return plan, moves, plan.robot.arm_columns[adder], after


def test_between_steps_the_inserting_arm_goes_straight_on_to_its_next_part(nextage):
    from dualasm.plan import Kind, check_plan

    plan, moves, cols, after = _after_ring1(nextage)
    # from backing off ring1 to the stand-off over ring2, not home first
    assert (after.step, after.kind) == (2, Kind.TRANSIT)
    assert not np.allclose(after.q[-1, cols], nextage.home[cols])
    at_home = [
        s.name for s in moves if s.kind is Kind.TRANSIT and np.allclose(s.q[-1, cols], nextage.home[cols])
    ]
    assert at_home == [moves[-1].name]  # home only at the end
    report = check_plan(plan)
    assert report.ok, report.findings


def test_where_the_way_on_cannot_be_planned_the_arm_goes_home_first(nextage, monkeypatch):
    from dualasm.plan import Kind
    from dualasm.planner._motions import Mover

    real = Mover.transit

    def transit(self, state, arm, q_goal, step, kind, gravity=None):
        cols = self.robot.arm_columns[arm]
        away = not np.allclose(state.q[cols], self.robot.home[cols])
        if kind is Kind.TRANSIT and away and not np.allclose(q_goal[cols], self.robot.home[cols]):
            return self._failed(state, arm, step, kind, "no way (test)")
        return real(self, state, arm, q_goal, step, kind, gravity)

    monkeypatch.setattr(Mover, "transit", transit)
    _, _, cols, after = _after_ring1(nextage)
    assert after.kind is Kind.TRANSIT and np.allclose(after.q[-1, cols], nextage.home[cols])
