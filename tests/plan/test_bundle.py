import dataclasses
import json
import shutil

import numpy as np
import pytest

from dualasm.cli import main
from dualasm.errors import DualasmError
from dualasm.plan import check_plan, plan_json, read_bundle, validate, write_bundle
from dualasm.planner import plan_task
from dualasm.task import load_task


@pytest.fixture(scope="module")
def planned(nextage, tmp_path_factory):
    plan = plan_task(load_task("rings"), nextage, seed=0)
    assert plan.status == "solved", plan.reason
    folder = tmp_path_factory.mktemp("bundle")
    write_bundle(plan, folder)
    return plan, folder


@pytest.fixture(scope="module")
def bundle(planned):
    return read_bundle(planned[1])


def test_bundle_holds_everything_and_reads_back(planned, bundle):
    plan, folder = planned
    for name in ("plan.json", "task.toml", "robot/nextage.urdf", "robot/nextage.toml"):
        assert (folder / name).is_file(), name
    names = ["base", "ring1", "ring2"]
    assert sorted(p.name for p in (folder / "parts").iterdir()) == sorted(
        [f"{n}.stl" for n in names] + [f"{n}_pieces.npz" for n in names]
    )
    # the task as planned: meshes and convex pieces from the bundle (not decomposed again), same
    # masses, start and assembled poses
    for p in plan.task.parts:
        q = bundle.task.part(p.name)
        assert q.mesh_file == (folder / "parts" / f"{p.name}.stl").resolve()
        assert q.pieces_file == (folder / "parts" / f"{p.name}_pieces.npz").resolve()
        assert len(q.part.pieces) == len(p.part.pieces)
        for a, b in zip(q.part.pieces, p.part.pieces, strict=True):
            assert np.allclose(a.vertices, b.vertices, atol=1e-12)
        assert q.part.mass == pytest.approx(p.part.mass)
        assert np.allclose(q.T_table_start, p.T_table_start, atol=1e-9)
        assert np.allclose(bundle.task.T_asm_part(p.name), plan.task.T_asm_part(p.name), atol=1e-9)
    assert bundle.robot.joint_names == plan.robot.joint_names
    assert len(bundle.segments) == len(plan.segments)
    for a, b in zip(bundle.segments, plan.segments, strict=True):
        assert a.kind == b.kind and np.array_equal(a.q, b.q) and np.array_equal(a.t, b.t)
    data = json.loads((folder / "plan.json").read_text())
    assert data["format"] == "dualasm.plan/1" and data["status"] == "solved"
    assert [s["added"] for s in data["steps"]] == ["ring1", "ring2"]
    # what the plan does reads back whole: the same choices, waypoints and times
    assert bundle.digest() == plan.digest()
    assert [s.counts for s in bundle.steps] == [s.counts for s in plan.steps]
    assert bundle.stats == plan.stats


def test_a_plan_in_memory_is_checked_as_its_bundle_is(planned, bundle):
    plan, _ = planned
    in_memory, read = check_plan(plan, collisions=False), check_plan(bundle, collisions=False)
    assert in_memory.ok and read.ok
    assert in_memory.checked == read.checked


def test_a_planned_bundle_passes_every_check(bundle):
    report = check_plan(bundle)
    assert report.ok, report.findings
    waypoints = sum(len(s.q) for s in bundle.segments)
    assert report.checked["collision"] == report.checked["limits"] == waypoints
    assert report.checked["gravity"] > 0 and report.checked["final poses"] == 2


def test_schema_errors_name_the_key(planned, tmp_path):
    data = plan_json(planned[0])
    validate(data, tmp_path / "plan.json")
    broken = {k: v for k, v in data.items() if k != "segments"}
    with pytest.raises(DualasmError, match="'segments' is a required property"):
        validate(broken, tmp_path / "plan.json")
    short = json.loads(json.dumps(data))
    short["segments"][3]["q"][0] = short["segments"][3]["q"][0][:-1]
    with pytest.raises(DualasmError, match=r"segments\[3\].*robot.joints"):
        validate(short, tmp_path / "plan.json")
    wrong = json.loads(json.dumps(data))
    wrong["segments"][0]["kind"] = "teleport"
    with pytest.raises(DualasmError, match=r"segments\[0\]\.kind"):
        validate(wrong, tmp_path / "plan.json")


def test_reading_a_folder_without_a_plan_says_so(tmp_path):
    with pytest.raises(DualasmError, match=r"no plan\.json"):
        read_bundle(tmp_path)


def _with_segment(bundle, i, **changes):
    segments = list(bundle.segments)
    segments[i] = dataclasses.replace(segments[i], **changes)
    return dataclasses.replace(bundle, segments=tuple(segments))


def test_check_catches_a_joint_jump_and_a_joint_past_its_limit(bundle):
    i = next(k for k, s in enumerate(bundle.segments) if s.kind == "transit" and len(s.q) > 4)
    q = bundle.segments[i].q.copy()
    q[2, 3] += 0.05
    report = check_plan(_with_segment(bundle, i, q=q), collisions=False)
    assert [f.check for f in report.findings] == ["continuity", "time"]  # too far, too fast
    assert "velocity limit" in report.failed("time")[0].message
    q = bundle.segments[i].q.copy()
    q[2:, 3] = bundle.robot.upper[3] + 0.01
    checks = {f.check for f in check_plan(_with_segment(bundle, i, q=q), collisions=False).findings}
    assert "limits" in checks


def test_check_catches_a_part_that_jumps_and_ends_off_its_seat(bundle):
    last = len(bundle.segments) - 1
    attached = {side: dict(parts) for side, parts in bundle.segments[last].attached.items()}
    side = next(s for s, parts in attached.items() if "ring2" in parts)
    moved = attached[side]["ring2"].copy()
    moved[:3, 3] += 0.002
    attached[side]["ring2"] = moved
    report = check_plan(_with_segment(bundle, last, attached=attached), collisions=False)
    assert {f.check for f in report.findings} == {"hand-over", "final poses"}


def test_check_catches_a_stricter_gravity_threshold(bundle):
    # ring1 turned more than 1 deg from straight up somewhere while it rides on the base
    steps = tuple(
        dataclasses.replace(s, threshold_deg=179.0) if s.part == "ring1" else s for s in bundle.task.steps
    )
    strict = dataclasses.replace(bundle, task=dataclasses.replace(bundle.task, steps=steps))
    report = check_plan(strict, collisions=False)
    # the plan kept 90 deg: the threshold is broken, and plan.json disagrees with the task
    assert {f.check for f in report.findings} == {"gravity", "task"}
    assert "ring1" in report.failed("gravity")[0].message


def test_check_catches_a_collision(bundle):
    # a table raised by 5 cm cuts through the parts' start poses and the grasps
    raised = dataclasses.replace(bundle.robot.config.table, height=bundle.robot.config.table.height + 0.05)
    robot = dataclasses.replace(bundle.robot, config=dataclasses.replace(bundle.robot.config, table=raised))
    report = check_plan(dataclasses.replace(bundle, robot=robot))
    assert "collision" in {f.check for f in report.findings}


def test_cli_plan_then_check(tmp_path, capsys):
    out = tmp_path / "rings"
    assert main(["plan", "rings", "--seed", "1", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "solved rings seed 1" in printed and "time per process" in printed
    assert main(["check", str(out)]) == 0
    assert "passes every check" in capsys.readouterr().out
    # a copy whose task demands more than the plan gives fails the check, exit 1
    shutil.copytree(out, tmp_path / "strict")
    toml = (tmp_path / "strict" / "task.toml").read_text()
    (tmp_path / "strict" / "task.toml").write_text(
        toml.replace("threshold_deg = 90.0", "threshold_deg = 179.0")
    )
    assert main(["check", str(tmp_path / "strict"), "--no-collisions"]) == 1
    assert "gravity" in capsys.readouterr().out


def test_cli_failed_plan_still_writes_its_bundle(tmp_path, capsys):
    out = tmp_path / "impossible"
    assert main(["plan", "rings", "--threshold-deg", "180", "--out", str(out)]) == 1
    assert "failed rings seed 0" in capsys.readouterr().out
    data = json.loads((out / "plan.json").read_text())
    assert data["status"] == "failed" and data["segments"] == []
    assert "no orientation keeps every loose part's free directions more than 180 deg" in data["reason"]
    assert main(["check", str(out)]) == 1


def test_cli_plan_rejects_bad_flags(tmp_path, capsys):
    assert main(["plan", "rings", "--orientations", "icosphere9", "--out", str(tmp_path)]) == 2
    assert "icosphere" in capsys.readouterr().err
    assert main(["plan", "rings", "--planner", "RRTstar", "--out", str(tmp_path)]) == 2
    assert main(["plan", "rings", "--threshold-deg", "200", "--out", str(tmp_path)]) == 2


def _blocks_at(tmp_path, threshold: float, cones: bool):
    text = load_task("blocks").source.read_text()
    gravity = f"[gravity]\n{'cones = true' if cones else ''}\nthreshold_deg = {threshold}\n"
    text = text.replace("[gravity]\nthreshold_deg = 175.0\n", gravity)
    text = "\n".join(line for line in text.splitlines() if not line.startswith("threshold_deg = 1"))
    path = tmp_path / f"blocks-{threshold}-{cones}.toml"
    path.write_text(text + "\n")
    return load_task(path)


def test_a_plan_with_free_cones_records_them_and_check_recomputes_them(nextage, tmp_path):
    """`blocks` with cones at 65 deg: every transfer records a row per free direction naming its
    block, and the bundle passes check, which works the cones out again from its own meshes. The
    same task planned with one removal direction per block tilts the tray further than the
    cones allow: read as a task with cones, that bundle fails the gravity check."""
    task = _blocks_at(tmp_path, 65.0, cones=True)
    assert task.cones and all(s.threshold_deg == 65.0 for s in task.steps)
    plan = plan_task(task, nextage, seed=0)
    assert plan.status == "solved", plan.reason
    write_bundle(plan, tmp_path / "cones")
    bundle = read_bundle(tmp_path / "cones")
    rows = [s.gravity for s in bundle.segments if s.gravity]
    assert rows and all(len(g.parts) == len(g.removal) > len(set(g.parts)) for g in rows)
    report = check_plan(bundle, collisions=False)
    assert report.ok, report.findings
    single = plan_task(_blocks_at(tmp_path, 65.0, cones=False), nextage, seed=0)
    assert single.status == "solved", single.reason
    folder = tmp_path / "single"
    write_bundle(single, folder)
    toml = (folder / "task.toml").read_text()
    assert "cones" not in toml
    (folder / "task.toml").write_text(toml.replace("[gravity]\n", "[gravity]\ncones = true\n", 1))
    findings = check_plan(read_bundle(folder), collisions=False).findings
    assert findings and {f.check for f in findings} == {"gravity"}
