"""Both arms at once: a fetch moved earlier while the other arm still moves, only where the two
stay apart; the pieces hold both arms' joints, pass the exact check and read back whole."""

from dataclasses import replace

import numpy as np
import pytest
from scipy.spatial import cKDTree

from dualasm.collision import SphereModel
from dualasm.plan import check_plan, read_bundle, write_bundle
from dualasm.planner import PlanConfig, plan_task
from dualasm.planner import _together as together
from dualasm.task import load_task


def _plans(name: str, robot):
    task = load_task(name)
    one = plan_task(task, robot, seed=0, config=PlanConfig(both_arms=False).for_task(task))
    both = plan_task(task, robot, seed=0)
    assert one.status == both.status == "solved"
    return one, both


@pytest.fixture(scope="module")
def wheel(nextage):
    return _plans("wheel", nextage)


def test_sooner_with_the_same_motions(wheel, tmp_path):
    one, both = wheel
    assert not any(s.also for s in one.segments) and any(s.also for s in both.segments)
    assert both.duration < 0.85 * one.duration
    assert both.motion_s == pytest.approx(one.motion_s, abs=1e-6)  # each arm moves as planned
    report = check_plan(both)
    assert report.ok, report.findings
    write_bundle(both, tmp_path / "wheel")
    back = read_bundle(tmp_path / "wheel")
    assert back.digest() == both.digest()
    assert [s.also for s in back.segments] == [s.also for s in both.segments]


def test_a_fetch_waits_where_the_arms_would_meet(wheel, nextage):
    """The right arm's first fetch started with the plan collides with the left hand (coal says
    so), so it starts later; the plan the planner gives passes the exact check (above)."""
    one, both = wheel
    blocks = together._blocks(one)
    fetch = next(b for b in blocks if b.fetch and b.arm != blocks[0].arm)
    placed = [(b, 0.0 if b is fetch else float(b.segments[0][1].times[0])) for b in blocks]
    rushed = replace(one, segments=tuple(together._pieces(placed, nextage)))
    hits = check_plan(rushed).failed("collision")
    assert hits and "left hand touches right hand" in hits[0].message
    checks = together._Checks(one, SphereModel.for_robot(nextage))
    left = together._timeline(placed[: blocks.index(fetch)], blocks[0].arm)
    assert not together._clear(fetch.at(0.0), left, checks, float(fetch.segments[0][1].times[0]))
    start = next(float(s.times[0]) for s in both.segments if s.name == fetch.segments[0][1].name)
    assert 0.0 < start < float(fetch.segments[0][1].times[0])


def test_pieces_keep_each_arm_on_its_own_path(wheel, nextage):
    """Every waypoint of an arm in the pieces lies on that arm's path as planned alone."""
    one, both = wheel
    for arm in ("left", "right"):
        cols = nextage.arm_columns[arm]
        alone = np.vstack([s.q[:, cols] for s in one.segments if s.arm == arm])
        merged = np.vstack([s.q[:, cols] for s in both.segments])
        nearest, _ = cKDTree(alone).query(merged, p=np.inf)
        assert nearest.max() <= one.max_joint_step + 1e-9


def test_the_sub_assembly_sets_off_while_the_other_hand_moves_on(nextage):
    """A later step's carry of the sub-assembly starts once the other hand has backed off the
    part it placed, while that hand still moves on (to its next part or home; wheel, seed 2):
    pieces named by the carry in which the other arm is on a transit. No retreat runs while the
    sub-assembly moves, and the plan passes the exact check."""
    task = load_task("wheel")
    plan = plan_task(task, nextage, seed=2)
    assert plan.status == "solved", plan.reason
    base, segs, robot = task.base.name, plan.segments, nextage

    def moving(piece):  # the other arm moves within the piece
        cols = robot.arm_columns["left" if piece.arm == "right" else "right"]
        return np.abs(piece.q[-1, cols] - piece.q[0, cols]).max() > 1e-3

    carries = [s for s in segs if s.kind == "transfer" and s.step >= 2 and base in s.attached[s.arm]]
    assert any(s.also == "transit" and moving(s) for s in carries), "no carry while the other hand moves on"
    assert all(s.gravity is not None for s in carries)  # under the gravity constraint, as planned
    assert not any(s.kind == "retreat" and s.also == "transfer" for s in segs)
    report = check_plan(plan)
    assert report.ok, report.findings
    one = plan_task(task, nextage, seed=2, config=PlanConfig(both_arms=False).for_task(task))
    assert plan.motion_s == pytest.approx(one.motion_s, abs=1e-6)


def test_a_part_is_carried_to_its_insertion_while_the_base_is_carried_to_its_pose(nextage):
    from dualasm.plan import Kind

    plan = plan_task(load_task("rings"), nextage, seed=0)
    assert plan.status == "solved", plan.reason
    both = [s for s in plan.segments if s.kind is Kind.TRANSFER and s.also is Kind.TRANSFER]
    assert both and all(s.step == 1 for s in both)
    report = check_plan(plan)
    assert report.ok, report.findings
