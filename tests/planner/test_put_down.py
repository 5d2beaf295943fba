"""Put-down and re-grasp of the sub-assembly, on the built-in ``crossbar``: no holding grasp of
the post leaves room for both rings, so the paper's single holding grasp fails, and so does the
table; the hand holds the post for the first ring, sets it down where it stood and takes it up
again with another grasp for the second. The exact re-check judges the ring resting on the
set-down post, and physics keeps both rings seated."""

import numpy as np
import pytest

from dualasm.geometry import rot_x
from dualasm.plan import Kind, check_plan, read_bundle, write_bundle
from dualasm.planner import PlanConfig, plan_task
from dualasm.sim import replay
from dualasm.task import load_task


@pytest.fixture(scope="module")
def crossbar():
    return load_task("crossbar")


@pytest.fixture(scope="module")
def put_down(crossbar, nextage):
    return plan_task(crossbar, nextage, seed=0)


def test_without_a_put_down_neither_a_hand_nor_the_table_holds_it(crossbar, nextage):
    plan = plan_task(crossbar, nextage, seed=0, config=PlanConfig(put_down=False))
    assert plan.status == "failed"
    assert "every holding grasp of post free at the start is in the way of a later insertion" in plan.reason
    assert "on the table" in plan.reason


def test_the_hand_sets_the_post_down_after_the_first_ring_and_takes_it_up_again(crossbar, put_down):
    plan = put_down
    assert plan.solved, plan.reason
    first, second = plan.steps
    assert first.put_down and not second.put_down
    assert not first.on_table and not second.on_table
    assert first.hold_grasp != second.hold_grasp  # taken up with another grasp
    assert "in the way of a later insertion" in plan.stats.counts.put_down
    # the set-down: straight down onto the table with the post and the first ring, then the hand
    # opens; the post lands where it started
    k = next(i for i, s in enumerate(plan.segments) if s.step == 1 and s.kind is Kind.REGRASP)
    down = plan.segments[k]
    assert set(down.attached[first.holding_arm]) == {"post", "ring1"}
    T_post = plan.carried(down)["post"][1][-1]
    T_stood = crossbar.T_world_start("post", plan.table_height)
    assert np.linalg.norm(T_post[:3, 3] - T_stood[:3, 3]) < 1e-4
    assert np.allclose(T_post[:3, :3], T_stood[:3, :3], atol=1e-3)
    # while it rests there the ring rests on it, judged by the re-check; then a hand takes both
    resting = [i for i, parts in enumerate(plan.on_table) if parts]
    assert resting and resting[0] > k and all(plan.on_table[i] == ["ring1"] for i in resting)
    taken = plan.segments[resting[-1] + 1]
    assert {"post", "ring1"} <= set(taken.attached[second.holding_arm])
    report = check_plan(plan)
    assert report.ok, report.findings


def test_the_resting_ring_is_judged_by_the_way_its_rod_points(crossbar, put_down):
    # set down as it stood, the rod is level: 90 deg from gravity, past the 80 deg threshold;
    # leaning 30 deg, the ring's end of the rod down (clear of the table, which would block it),
    # the ring would slide off
    plan, h = put_down, put_down.table_height
    T_stood = crossbar.T_world_start("post", h)
    (level,) = plan.resting_loose(T_stood, ["ring1"])
    assert level.angle_deg[0] == pytest.approx(90.0, abs=1e-6) and level.angle_deg[0] > level.threshold_deg
    leaning = T_stood.copy()
    leaning[:3, :3] = rot_x(np.radians(-30.0)) @ T_stood[:3, :3]
    leaning[2, 3] += 0.05
    (tipped,) = plan.resting_loose(leaning, ["ring1"])
    assert tipped.angle_deg[0] == pytest.approx(60.0, abs=1e-6) and tipped.angle_deg[0] < tipped.threshold_deg


def test_the_bundle_says_where_the_sub_assembly_is_put_down(put_down, tmp_path):
    write_bundle(put_down, tmp_path / "bundle")
    assert '"then": "put down"' in (tmp_path / "bundle" / "plan.json").read_text()
    back = read_bundle(tmp_path / "bundle")
    assert back.steps[0].put_down and back.digest() == put_down.digest()


def test_the_same_seed_gives_the_same_put_down_plan(crossbar, nextage, put_down):
    assert plan_task(crossbar, nextage, seed=0).digest() == put_down.digest()


def test_physics_keeps_both_rings_seated_through_the_put_down(put_down):
    report, _ = replay(put_down)
    assert [s.status for s in report.seats] == ["seated", "seated"]
    assert report.passed and report.verdict == "passed"
