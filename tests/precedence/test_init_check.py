"""`dualasm init --check` says what `init` would refuse or flag, from the meshes alone and
writing nothing; `init` itself leaves nothing behind when it refuses, even after it has begun
writing the task."""

import numpy as np
import pytest
import trimesh
from cad import box, pin_through_plate, write_meshes  # tests/ is on sys.path (conftest.py's folder)

from dualasm.cli import main
from dualasm.workflows import InferOptions, check_product, infer_task


def _through_hole(folder) -> None:
    write_meshes(folder, pin_through_plate())


def _listing(root) -> list[str]:
    return sorted(str(p.relative_to(root)) for p in root.rglob("*"))


def test_check_refuses_a_collision_as_init_does_and_writes_nothing(tmp_path, capsys):
    cad = tmp_path / "cad"
    write_meshes(cad, {"a": box((0.04, 0.04, 0.02), (0, 0, 0)), "b": box((0.02, 0.02, 0.02), (0, 0, 0.015))})
    before = _listing(tmp_path)
    assert main(["init", str(cad), "--check", "--units", "mm"]) == 2
    err = " ".join(capsys.readouterr().err.split())
    assert "parts 'a' and 'b' collide: one reaches 5.00 mm into the other" in err
    assert _listing(tmp_path) == before


def test_check_flags_the_pin_that_no_orientation_keeps_at_90(tmp_path, capsys):
    _through_hole(tmp_path / "cad")
    before = _listing(tmp_path)
    common = ["init", str(tmp_path / "cad"), "--check", "--directions", "icosphere1"]
    assert main(common) == 0  # at the default, init lowers the pin's threshold to where friction holds
    captured = capsys.readouterr()
    err, out = " ".join(captured.err.split()), " ".join(captured.out.split())
    assert "gravity: pin: threshold 68.4 deg, free along [0.00, 0.00, 1.00] and [0.00, 0.00, -1.00]" in err
    assert "init would go on to plan: order plate -> pin" in out
    assert main([*common, "--threshold-deg", "90"]) == 1  # the user's 90 cannot keep it: flagged
    captured = capsys.readouterr()
    assert "no orientation keeps every loose part's free directions more than 90 deg" in " ".join(
        captured.err.split()
    )
    assert "cannot plan" in captured.out
    assert _listing(tmp_path) == before


def test_check_finds_what_init_writes(tmp_path, write_product):
    write_product(tmp_path / "cad", 1000.0)
    options = InferOptions(directions="icosphere1", trials=0)
    checked = check_product([tmp_path / "cad"], options)
    inferred = infer_task([tmp_path / "cad"], tmp_path / "t.toml", options)
    assert checked.names == inferred.names
    assert checked.order.parts == inferred.order.parts
    assert checked.unseatable == inferred.unseatable == ()
    for a, b in zip(checked.order.steps, inferred.order.steps, strict=True):
        assert np.allclose(a.removal, b.removal)
    assert (tmp_path / "t.toml").is_file() and (tmp_path / "t_meshes").is_dir()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no staging folder left


@pytest.mark.parametrize("check", [False, True])
def test_a_task_the_loader_refuses_leaves_nothing_behind(tmp_path, capsys, check):
    """A ball has no stable resting face: the task loader refuses the task init has written; the
    refusal names the task file the user asked for, and nothing is left."""
    ball = trimesh.creation.icosphere(subdivisions=4, radius=0.01)
    ball.apply_translation((0, 0, 0.01))
    write_meshes(tmp_path / "cad", {"plate": box((0.04, 0.04, 0.01), (0, 0, -0.005)), "ball": ball})
    before = _listing(tmp_path)
    out = tmp_path / "t.toml"
    args = ["init", str(tmp_path / "cad"), "--units", "mm", *(["--check"] if check else ["--out", str(out)])]
    assert main(args) == 2
    err = " ".join(capsys.readouterr().err.split())
    assert "part 'ball' has no stable resting face on a flat table" in err
    assert ("the task init would write" if check else f"{out} (not written)") in err
    assert _listing(tmp_path) == before


def test_init_asks_for_out_unless_checking(tmp_path, capsys, write_product):
    write_product(tmp_path / "cad", 1000.0)
    assert main(["init", str(tmp_path / "cad")]) == 2
    assert "--out TASK.toml is required (or --check" in capsys.readouterr().err
    assert main(["init", str(tmp_path / "cad"), "--check", "--out", str(tmp_path / "t.toml")]) == 2
    assert "writes nothing" in capsys.readouterr().err


def test_when_no_base_placement_plans_init_names_the_next_moves(tmp_path, capsys, write_product, monkeypatch):
    """The planner refusing every placement (here made to): exit 1, the task written and saying
    so, and what to change next."""
    from types import SimpleNamespace

    from dualasm.workflows import _infer

    failed = SimpleNamespace(solved=False, status="failed", reason="step 1 (left arm holding): blocked")
    monkeypatch.setattr(_infer, "plan_task", lambda *_a, **_k: failed)
    write_product(tmp_path / "cad", 1000.0)
    out = tmp_path / "t.toml"
    args = ["init", str(tmp_path / "cad"), "--out", str(out), "--directions", "icosphere1", "--trials", "1"]
    assert main(args) == 1
    err = " ".join(capsys.readouterr().err.split())
    assert "next: --trials" in err and "start placements" in err
    assert "next: --base PART puts the others onto another part (block, peg)" in err
    assert out.read_text().startswith("# None of 1 base placements planned (seed 0); the last: step 1")
