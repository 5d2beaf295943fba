"""The table as the holder. A plate wider than the gripper opens lies on the table: no hand can
take it, so no hand can hold the sub-assembly, and the paper's scheme fails. With the table as
the holder the plate stays where it lies and the peg goes into its pocket from above; the exact
re-check passes the plan and physics keeps the peg seated with the plate free on the table. Where
the base lies out of the inserting arm's reach, a hand first carries it to a spot of the table
from which the table-held steps work."""

import dataclasses
import re

import numpy as np
import pytest
from cad import (
    peg_in_pocket,
    pin_flush_in_plate,
    write_meshes,
)  # tests/ is on sys.path (conftest.py's folder)

from dualasm.cli import main
from dualasm.plan import check_plan, read_bundle, write_bundle
from dualasm.planner import PlanConfig, plan_task
from dualasm.sim import replay
from dualasm.task import load_task


@pytest.fixture(scope="module")
def pocket_task(tmp_path_factory):
    root = tmp_path_factory.mktemp("pocket")
    write_meshes(root / "cad", peg_in_pocket())
    out = root / "pocket.toml"
    assert main(["init", str(root / "cad"), "--out", str(out), "--trials", "1"]) == 0
    text, n = re.subn(
        r'(name = "plate"\n.*\n.*\n)start = \{[^}]*\}',
        r"\1start = { xyz = [0.36, 0.0, 0.012], rpy_deg = [0, 0, 0] }",
        out.read_text(),
    )
    assert n == 1
    out.write_text(text)  # lying flat in front of the robot, where either arm reaches
    return load_task(out)


@pytest.fixture(scope="module")
def on_table(pocket_task, nextage):
    return plan_task(pocket_task, nextage, seed=0)


def test_no_hand_can_hold_the_plate_without_the_table(pocket_task, nextage):
    plan = plan_task(pocket_task, nextage, seed=0, config=PlanConfig(table=False))
    assert plan.status == "failed"
    assert "plate" in plan.reason and "no grasp" in plan.reason


def test_the_plate_stays_where_it_lies_and_the_peg_goes_in_from_above(pocket_task, on_table):
    plan = on_table
    assert plan.solved, plan.reason
    (step,) = plan.steps
    assert step.on_table and step.pose is None and step.hold_grasp is None
    assert plan.stats.counts.on_table  # why: no hand could hold it
    T_start = pocket_task.T_world_start("plate", plan.table_height)
    assert np.allclose(step.T_world_asm, T_start)
    # no hand ever carries the plate; the peg is carried by the inserting arm only
    assert all("plate" not in seg.attached[side] for seg in plan.segments for side in seg.attached)
    insert = next(seg for seg in plan.segments if seg.kind == "insert")
    assert insert.arm == step.assembling_arm and "peg" in insert.attached[step.assembling_arm]
    # after the release the peg rests on the plate, seated
    last = len(plan.segments) - 1
    assert plan.seated(plan.segments[last]) == ["peg"]
    assert check_plan(plan).ok


def test_the_bundle_says_the_table_holds_it(on_table, tmp_path):
    folder = tmp_path / "bundle"
    write_bundle(on_table, folder)
    data = (folder / "plan.json").read_text()
    assert '"held_by": "table"' in data
    back = read_bundle(folder)
    assert back.steps[0].on_table and back.digest() == on_table.digest()
    assert check_plan(back).ok


def test_check_judges_the_resting_parts_against_gravity(on_table):
    """The same plan with the peg free sideways (not held by the table, at 90 deg to gravity):
    the check's gravity finding names it."""
    plan = on_table
    step = dataclasses.replace(plan.task.steps[0], removal=np.array([1.0, 0.0, 0.0]))
    sideways = dataclasses.replace(plan, task=dataclasses.replace(plan.task, steps=(step,), free=None))
    report = check_plan(sideways, collisions=False)
    assert {f.check for f in report.findings} == {"gravity"}
    assert "peg: removal at 90.0 deg" in report.findings[0].message
    assert check_plan(plan, collisions=False).ok


def test_physics_keeps_the_peg_seated_with_the_plate_free(on_table):
    report, _ = replay(on_table)
    assert report.passed, report.summary()
    assert [s.status for s in report.seats] == ["seated"]


@pytest.fixture(scope="module")
def flush_pin_task(tmp_path_factory):
    """`init` on a 7 cm plate with a pin through it, flush with its underside: the pin is free
    both ways (at 90 deg no orientation in a hand keeps it); the plate lies flat on the left,
    where the right arm cannot insert the pin into it."""
    root = tmp_path_factory.mktemp("flush")
    write_meshes(root / "cad", pin_flush_in_plate())
    out = root / "flush.toml"
    assert main(["init", str(root / "cad"), "--out", str(out), "--trials", "1", "--units", "mm"]) == 0
    text = re.sub(
        r'(name = "plate"\n.*\n.*\n)start = \{[^}]*\}',
        r"\1start = { xyz = [0.30, 0.20, 0.012], rpy_deg = [0, 0, 0] }",
        out.read_text(),
    )
    text, n = re.subn(r"threshold_deg = 68.4[^\n]*\n", "threshold_deg = 90\n", text)  # the pin's step
    assert n == 1
    out.write_text(text)
    return load_task(out)


def test_a_hand_moves_the_base_to_where_the_table_can_hold_it(flush_pin_task, nextage):
    task = flush_pin_task
    held = plan_task(task, nextage, seed=0, config=PlanConfig(table=False))
    assert held.status == "failed" and "no orientation keeps every loose part" in held.reason
    plan = plan_task(task, nextage, seed=0)
    assert plan.solved, plan.reason
    assert plan.stats.counts.regrasps == ("plate",)  # carried to another spot first
    moved = next(seg for seg in plan.segments if seg.kind == "regrasp")
    assert "plate" in moved.attached[moved.arm]
    (step,) = plan.steps
    assert step.on_table
    start = task.T_world_start("plate", plan.table_height)
    assert np.linalg.norm(step.T_world_asm[:2, 3] - start[:2, 3]) > 0.03
    insert = next(seg for seg in plan.segments if seg.kind == "insert")
    assert plan.allowed_contacts(insert) >= {frozenset(("pin", "plate")), frozenset(("pin", "table"))}
    assert check_plan(plan).ok
    report, _ = replay(plan)
    assert report.passed, report.summary()


def _a_first_pose_no_hand_can_use(task, robot) -> int:
    """An assembly pose of rings' step 1 at which no pair of grasps works for either arm."""
    from dualasm.planner._plan import _ready, _setting, _Tally
    from dualasm.planner._select import select_step

    ready = _ready(task, robot, lambda _s: None)
    setting, _ = _setting(ready, robot, PlanConfig().for_task(ready), _Tally(), lambda _s: None)
    for p in setting.allowed_poses(1):
        only = dataclasses.replace(setting, config=dataclasses.replace(setting.config, first_poses=(int(p),)))
        if not any(
            select_step(only, 1, arm, rng=np.random.default_rng(0)).solved for arm in ("left", "right")
        ):
            return int(p)
    raise AssertionError("every pose of step 1 works for some hand")


def test_the_table_holds_the_first_step_and_a_hand_takes_the_sub_assembly_up(nextage):
    """rings with step 1 held to an assembly pose no hand can use: a hand carries the base to
    the middle of the table, ring1 goes on there (its branch points up), the left hand takes the
    base with ring1 on it from the table and holds it in the air for ring2 (whose branch is
    horizontal: the table cannot hold it)."""
    task = load_task("rings")
    config = PlanConfig().for_task(task)
    pose = _a_first_pose_no_hand_can_use(task, nextage)
    config = dataclasses.replace(config, select=dataclasses.replace(config.select, first_poses=(pose,)))
    held = plan_task(task, nextage, seed=0, config=dataclasses.replace(config, table=False))
    assert held.status == "failed" and held.reason.startswith("step 1")
    plan = plan_task(task, nextage, seed=0, config=config)
    assert plan.solved, plan.reason
    one, two = plan.steps
    assert one.on_table and not two.on_table
    assert plan.stats.counts.regrasps == ("base",)  # carried to the middle first
    hand = two.holding_arm
    taken = next(s for s in plan.segments if s.step == 2 and "base" in s.attached[hand])
    assert "lift" in (taken.kind, taken.also)
    assert set(taken.attached[hand]) == {"base", "ring1"}  # taken up with ring1 seated on it
    assert plan.seated(taken) == ["ring1"]
    assert check_plan(plan).ok
    report, _ = replay(plan)
    assert report.passed, report.summary()
