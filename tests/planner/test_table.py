"""The table as the holder. A plate wider than the gripper opens lies on the table: no hand can
take it, so no hand can hold the sub-assembly, and the paper's scheme fails. With the table as
the holder the plate stays where it lies and the peg goes into its pocket from above; the exact
re-check passes the plan and physics keeps the peg seated with the plate free on the table."""

import dataclasses
import re

import numpy as np
import pytest
from cad import peg_in_pocket, write_meshes  # tests/ is on sys.path (conftest.py's folder)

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
