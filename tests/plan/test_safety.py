"""Nothing lost, nothing bad accepted: where a bundle may be written, what an interrupted or
failed write leaves, and the check judging by its own limits."""

import json
import shutil
from pathlib import Path

import pytest
from conftest import MINIMAL_TASK  # tests/ is on sys.path (pytest puts conftest.py's folder there)

from dualasm.cli import main
from dualasm.errors import DualasmError
from dualasm.plan import check_plan, read_bundle, write_bundle

#: The minimal task with the block as a user's mesh in millimetres beside the task file.
CUBE_TASK = (
    MINIMAL_TASK.replace('builder = "block"', 'mesh = "parts/cube.stl"\nmesh_scale = 0.001').replace(
        "xyz = [0.0, 0.0, 0.012]", "xyz = [0.0, 0.0, 0.0245]"
    )  # the cube is centred on its origin
)


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.fixture
def peg_plan(built_bundle):
    return built_bundle("peg")[0]


@pytest.fixture
def user_folder(tmp_path):
    """A user's folder: a task file and a mesh in millimetres beside it."""
    import trimesh

    (tmp_path / "parts").mkdir()
    trimesh.creation.box((25.0, 25.0, 25.0)).export(tmp_path / "parts" / "cube.stl")
    (tmp_path / "task.toml").write_text(CUBE_TASK)
    return tmp_path


def test_plan_never_writes_over_its_own_inputs(user_folder, monkeypatch, capsys):
    before = _snapshot(user_folder)
    monkeypatch.chdir(user_folder)
    for out in (".", "parts", str(user_folder)):
        for force in ([], ["--force"]):
            assert main(["plan", "task.toml", "--out", out, *force]) == 2
            err = capsys.readouterr().err
            assert "an input of this task" in err and err.count("\n") == 1, err
    assert _snapshot(user_folder) == before


@pytest.mark.parametrize("out", ["", "  "])
def test_an_empty_out_is_refused(out, capsys):
    assert main(["plan", "peg", "--out", out]) == 2
    assert "empty folder name" in capsys.readouterr().err


def test_a_bundle_is_replaced_only_when_asked(peg_plan, tmp_path):
    out = tmp_path / "bundle"
    write_bundle(peg_plan, out)
    before = _snapshot(out)
    with pytest.raises(DualasmError, match="holds a bundle already; pass --force"):
        write_bundle(peg_plan, out)
    link = tmp_path / "link"
    link.symlink_to(out, target_is_directory=True)
    with pytest.raises(DualasmError, match="holds a bundle already"):
        write_bundle(peg_plan, link)  # the same through a symlink
    assert _snapshot(out) == before
    (out / "parts" / "stale.stl").write_bytes(b"left over")
    write_bundle(peg_plan, out, force=True)
    assert not (out / "parts" / "stale.stl").exists()  # replaced whole, nothing of the old one left
    assert read_bundle(out).status == "solved"
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []  # no temporary left


def test_a_folder_that_is_not_a_bundle_is_refused(peg_plan, tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(DualasmError, match="not a dualasm bundle"):
        write_bundle(peg_plan, tmp_path, force=True)
    (tmp_path / "file").write_text("x")
    with pytest.raises(DualasmError, match="is a file"):
        write_bundle(peg_plan, tmp_path / "file")
    with pytest.raises(DualasmError, match="is a file; expected folders"):
        write_bundle(peg_plan, tmp_path / "file" / "bundle")
    write_bundle(peg_plan, tmp_path / "new" / "folders" / "bundle")  # the folders on the way are made
    assert (tmp_path / "new" / "folders" / "bundle" / "plan.json").is_file()
    assert (tmp_path / "notes.txt").read_text() == "mine"


@pytest.mark.parametrize("failure", [OSError(28, "No space left on device"), KeyboardInterrupt()])
def test_a_write_cut_short_leaves_the_old_bundle_as_it_was(peg_plan, tmp_path, monkeypatch, failure):
    out = tmp_path / "bundle"
    write_bundle(peg_plan, out)
    before = _snapshot(out)
    import trimesh

    def broken(*args, **kwargs):
        raise failure

    monkeypatch.setattr(trimesh.Trimesh, "export", broken)
    with pytest.raises(DualasmError if isinstance(failure, OSError) else KeyboardInterrupt):
        write_bundle(peg_plan, out, force=True)
    assert _snapshot(out) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bundle"]  # the partial one is gone


def test_ctrl_c_is_one_line_and_exit_130(tmp_path, monkeypatch, capsys):
    import dualasm.workflows

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(dualasm.workflows, "plan_product", interrupted)
    assert main(["plan", "peg", "--out", str(tmp_path / "p")]) == 130
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "interrupted" in err and "Traceback" not in err
    assert not (tmp_path / "p").exists()


@pytest.fixture
def peg_bundle(built_bundle, tmp_path):
    out = tmp_path / "peg"
    shutil.copytree(built_bundle("peg")[1], out)
    return out


def _edit(folder: Path, change) -> None:
    path = folder / "plan.json"
    data = json.loads(path.read_text())
    change(data)
    path.write_text(json.dumps(data))


def test_check_uses_its_own_joint_step_not_the_bundles(peg_bundle, capsys):
    def thin(data):
        data["max_joint_step"] = 10.0
        seg = max(data["segments"], key=lambda s: len(s["q"]))
        keep = [0, len(seg["q"]) - 1]
        seg["q"], seg["t"] = [seg["q"][i] for i in keep], [seg["t"][i] for i in keep]

    _edit(peg_bundle, thin)
    report = check_plan(read_bundle(peg_bundle), collisions=False)
    assert "continuity" in {f.check for f in report.findings}
    # the same bundle passes when the user asks for its stated limit on purpose
    assert main(["check", str(peg_bundle), "--no-collisions", "--max-joint-step", "10"]) == 0
    assert main(["check", str(peg_bundle), "--no-collisions"]) == 1
    capsys.readouterr()


def test_check_refuses_numbers_that_are_not_finite(peg_bundle, tmp_path, capsys):
    copy = tmp_path / "nan"
    shutil.copytree(peg_bundle, copy)

    def nan(data):
        data["segments"][1]["t"][0] = float("nan")  # json writes NaN, which JSON does not have

    _edit(copy, nan)
    assert "NaN" in (copy / "plan.json").read_text()
    assert main(["check", str(copy)]) == 2
    assert "NaN" in capsys.readouterr().err

    def marked(data):
        data["segments"][2]["q"][1][3] = 12345.678

    _edit(peg_bundle, marked)
    path = peg_bundle / "plan.json"
    path.write_text(path.read_text().replace("12345.678", "1e400"))  # valid JSON, read as infinity
    report = check_plan(read_bundle(peg_bundle), collisions=False)
    assert "finite" in {f.check for f in report.findings}


def test_check_compares_plan_json_with_the_task(peg_bundle):
    def disagree(data):
        data["steps"][0]["threshold_deg"] += 5.0
        name = next(iter(data["parts"]))
        data["parts"][name]["mass"] *= 2

    _edit(peg_bundle, disagree)
    report = check_plan(read_bundle(peg_bundle), collisions=False)
    messages = " ".join(f.where for f in report.failed("task"))
    assert "threshold_deg" in messages and "mass" in messages


@pytest.mark.parametrize(
    "content",
    [b"\xff\xfe not utf-8", b"[" * 100_000 + b"]" * 100_000, b"[1, 2, 3]", b'{"format": "dualasm.plan/1"'],
    ids=["not-utf8", "nested", "not-an-object", "cut-short"],
)
def test_a_broken_plan_json_is_one_line(tmp_path, content, capsys):
    (tmp_path / "plan.json").write_bytes(content)
    assert main(["check", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("dualasm: error: ") and err.count("\n") == 1 and "plan.json" in err


def test_a_plan_json_that_is_a_folder_or_a_task_that_is_not_utf8(tmp_path, capsys):
    (tmp_path / "plan.json").mkdir()
    assert main(["check", str(tmp_path)]) == 2
    task = tmp_path / "task.toml"
    task.write_bytes(b'name = "\xff"\n')
    assert main(["show", str(task)]) == 2
    assert "not UTF-8" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("old", "new"),
    [
        ("xyz = [0.30, -0.15, 0.0]", "xyz = [nan, -0.15, 0.0]"),
        ("xyz = [0.30, -0.15, 0.0]", "xyz = [0.30, inf, 0.0]"),
        ("removal = [0.0, 0.0, 1.0]", "removal = [0.0, 0.0, 1.0]\nthreshold_deg = nan"),
        ("removal = [0.0, 0.0, 1.0]", "removal = [0.0, 0.0, 1.0]\ninsert_distance = inf"),
    ],
)
def test_numbers_in_a_task_must_be_finite(write_task, old, new, capsys):
    path = write_task((old, new))
    assert main(["show", str(path)]) == 2
    err = capsys.readouterr().err
    assert "finite" in err and err.count("\n") == 1, err


def test_a_part_mesh_that_is_a_folder(peg_bundle, capsys):
    (peg_bundle / "parts" / "peg.stl").unlink()
    (peg_bundle / "parts" / "peg.stl").mkdir()
    assert main(["check", str(peg_bundle)]) == 2
    assert "peg.stl: is a folder; expected a mesh file" in capsys.readouterr().err


def test_a_robot_config_with_an_absurd_table(tmp_path, write_task, capsys):
    from importlib import resources

    data = resources.files("dualasm.robot") / "data"
    text = (data / "nextage.toml").read_text().replace("height = -0.08", "height = 1e308")
    (tmp_path / "robot.toml").write_text(
        text.replace('urdf = "nextage.urdf"', f'urdf = "{data / "nextage.urdf"}"')
    )
    task = write_task(('robot = "nextage"', 'robot = "robot.toml"'))  # beside robot.toml
    assert main(["show", str(task)]) == 2
    assert "table.height: found 1e+308; expected a number in [-2.0, 2.0]" in capsys.readouterr().err


def test_seed_must_not_be_negative(tmp_path, capsys):
    assert main(["plan", "peg", "--seed", "-1", "--out", str(tmp_path / "p")]) == 2
    assert "--seed -1: expected an integer >= 0" in capsys.readouterr().err


@pytest.mark.parametrize("delay_s", [0.3, 0.6, 0.9])  # a warm `plan rings` is done in about 1.4 s
def test_a_real_ctrl_c_while_libraries_load_is_one_line_and_exit_130(tmp_path, delay_s):
    """SIGINT to `dualasm plan` while it imports its libraries (some of which swallow a
    KeyboardInterrupt as they import): one line, exit 130, no bundle, whenever it comes."""
    import signal
    import subprocess
    import sys
    import time

    out = tmp_path / "rings"
    ours = signal.signal(signal.SIGINT, signal.default_int_handler)  # not a background job's SIG_IGN
    try:
        proc = subprocess.Popen(
            [sys.executable, "-m", "dualasm", "plan", "rings", "--out", str(out)],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            text=True,
        )
    finally:
        signal.signal(signal.SIGINT, ours)
    time.sleep(delay_s)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert err.count("\n") == 1 and "interrupted" in err and "Traceback" not in err, err
    assert not out.exists()
