"""`dualasm bench scale`: its synthetic tasks are valid, start where the robot can work, and
grow as they say; the quick run writes its tables and plot."""

import csv

import numpy as np
import pytest

from dualasm.authoring import ReachMap
from dualasm.bench._scale import HUB_BRANCHES, hub_parts, plate_parts, scale_task
from dualasm.cli import main
from dualasm.errors import DualasmError
from dualasm.planner import check_clear_of_robot


@pytest.mark.parametrize("name", ["hub-3", "hub-5", "plate-4", "plate-8"])
def test_synthetic_tasks_load_and_start_where_the_arms_work(name, nextage):
    task = scale_task(name)  # validated: no overlaps at the start or assembled poses, stable starts
    family, size = name.split("-")
    assert len(task.steps) == int(size) and task.name == name
    check_clear_of_robot(task, nextage)
    right = ReachMap.measure(nextage, "right")
    for p in task.parts[1:]:  # what the other arm fetches lies in its reach
        assert right.contains(p.T_table_start[None, :2, 3])[0], p.name
    for s in task.steps:
        assert np.isclose(np.linalg.norm(s.removal), 1.0)
    if family == "hub":  # each ring slides off along its branch, pointing out of the hub's face
        for s, (d, _) in zip(task.steps, HUB_BRANCHES, strict=False):
            assert np.allclose(s.removal, d) and np.dot(s.T_asm_part[:3, 3] - [0, 0, 0.025], d) > 0
        assert task.steps[0].threshold_deg == (90.0 if int(size) <= 3 else 80.0)


def test_the_families_refuse_sizes_they_cannot_build():
    with pytest.raises(DualasmError, match="hub-6"):
        hub_parts(6)
    with pytest.raises(DualasmError, match="plate-0"):
        plate_parts(0)
    _, steps = plate_parts(6)  # two rows beyond four blocks, no two at the same place
    xy = np.array([s["pose"]["xyz"][:2] for s in steps])
    assert len(np.unique(xy.round(6), axis=0)) == 6 and len(set(xy[:, 1].round(6))) == 2


def test_bench_scale_quick_writes_its_tables(tmp_path, capsys):
    assert main(["bench", "scale", "--quick", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "hub-2" in out and "plate-2" in out
    with open(tmp_path / "scale.csv") as f:
        rows = list(csv.DictReader(f))
    assert [r["task"] for r in rows] == ["hub-2", "plate-2"]
    assert all(r["status"] == "solved" and float(r["peak_mib"]) > 50 for r in rows)
    assert all(float(r["plan_s"]) > 0 and int(r["poses_tried"]) >= 1 for r in rows)
    md = (tmp_path / "scale.md").read_text()
    assert "| hub-2 | 2 | 1/1 |" in md and "scale.png" in md
    assert (tmp_path / "scale.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    ("name", "said"), [("nope", "neither a task file"), ("hub-9", "hub-9"), ("plate-0", "plate-0")]
)
def test_bench_scale_refuses_a_bad_name_before_planning(name, said, tmp_path, capsys):
    assert main(["bench", "scale", "--tasks", f"hub-2,{name}", "--out", str(tmp_path)]) == 2
    assert said in capsys.readouterr().err
    assert not (tmp_path / "scale.csv").exists()


@pytest.mark.parametrize("n", [8, 10])
def test_plates_of_many_blocks_plan(n, nextage):
    from dualasm.planner import plan_task

    plan = plan_task(scale_task(f"plate-{n}"), nextage, seed=0)
    assert plan.status == "solved", plan.reason
    assert len(plan.steps) == n


def test_the_other_hand_taking_its_approach_width_at_home_is_checked_with_the_pair(nextage, monkeypatch):
    """plate-8 at 40 positions chose a pair whose other hand, at home, closes its jaws onto the
    plate the first hand holds there: the motion then failed at its start in every round."""
    from dualasm.bench import _scale
    from dualasm.planner import plan_task

    monkeypatch.setattr(_scale, "PLATE_SPACE", {**_scale.PLATE_SPACE, "positions": 40})
    task = scale_task("plate-8")
    assert task.space["positions"] == 40
    plan = plan_task(task, nextage, seed=0)
    assert "start state invalid" not in plan.reason
    assert plan.status == "failed" and "works for both hands" in plan.reason  # no such pair left
