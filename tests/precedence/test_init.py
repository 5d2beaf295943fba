"""`dualasm init`: a folder of meshes in assembled pose (a plate with a square blind hole, a
block resting on it, a peg in the hole) becomes a task that loads, with the plate as the base,
both parts going on from above, and the insertion as long as the peg's engagement."""

from pathlib import Path

import numpy as np
import pytest

import dualasm
from dualasm.cli import main
from dualasm.precedence import guess_units
from dualasm.task import load_task


def test_init_makes_a_task_that_loads(tmp_path, capsys, write_product):
    write_product(tmp_path / "cad", 1000.0)  # millimetres
    out = tmp_path / "product.toml"
    args = ["init", str(tmp_path / "cad"), "--out", str(out), "--directions", "icosphere1", "--trials", "0"]
    assert main(args) == 0
    err = capsys.readouterr().err
    assert "units: mm (guessed" in err
    task = load_task(out)  # validates: meshes closed, stable start poses, no overlaps
    assert task.parts[0].name == "plate"
    by_part = {s.part: s for s in task.steps}
    assert set(by_part) == {"block", "peg"}
    for s in task.steps:
        assert np.allclose(s.removal, [0, 0, 1], atol=1e-6), s.part
    assert by_part["peg"].insert_distance >= 0.014  # the peg is 14 mm deep in its hole
    # the assembled poses put the parts back where CAD had them, relative to the plate
    peg_in_plate = task.T_asm_part("peg")[:3, 3]
    assert np.allclose(peg_in_plate, [0.03, 0.0, 0.016], atol=1e-6)  # the boxes' centres: 6 mm vs -10 mm
    assert "Made by `dualasm init`" in out.read_text()
    assert (tmp_path / "product_meshes" / "peg.ply").is_file()
    # nothing is overwritten without --force
    assert main(["init", str(tmp_path / "cad"), "--out", str(out)]) == 2
    assert "exists" in capsys.readouterr().err


def test_ambiguous_units_are_refused_naming_the_flag(tmp_path, capsys, write_product):
    write_product(tmp_path / "cad", 500.0)  # 60 units across: 6 cm in mm or 60 cm in cm
    assert guess_units(60.0) == ["mm", "cm"]
    assert main(["init", str(tmp_path / "cad"), "--out", str(tmp_path / "t.toml")]) == 2
    assert "--units" in capsys.readouterr().err
    assert not (tmp_path / "t.toml").exists()


@pytest.mark.parametrize(("size", "units"), [(15.2, ["cm"]), (0.15, ["m"]), (150.0, ["mm"]), (2000.0, [])])
def test_units_are_guessed_from_the_size(size, units):
    assert guess_units(size) == units


FABRICA = Path(dualasm.__file__).parent / "data" / "fabrica"


def test_a_real_cad_assembly_becomes_a_task_that_plans(tmp_path, capsys, nextage):
    """The Fabrica beam (5 parts, cm): posts in a base's mortises, cross beams on the posts."""
    beam = FABRICA / "beam"  # shipped with the package
    out = tmp_path / "beam.toml"
    assert main(["init", str(beam), "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert "solved" in err
    task = load_task(out)
    assert task.parts[0].name == "part6"  # the long base beam
    assert [s.part for s in task.steps][:1] in (["part2"], ["part3"])  # a post goes on first
    for s in task.steps:
        assert np.allclose(s.removal, [0, 0, 1], atol=1e-6)  # everything goes on from above
    from dualasm.planner import plan_task

    assert plan_task(task, nextage, seed=0).status == "solved"


def test_plan_takes_a_folder_of_meshes(tmp_path, capsys):
    out = tmp_path / "bundle"
    assert main(["plan", str(FABRICA / "beam"), "--out", str(out)]) == 0
    err = " ".join(capsys.readouterr().err.split())  # however the terminal wraps it
    assert "inferring the task" in err
    from dualasm.plan import read_bundle

    bundle = read_bundle(out)  # the inferred task travels in the bundle, with its meshes
    assert bundle.status == "solved"
    assert sorted(p.name for p in bundle.task.parts) == ["part0", "part1", "part2", "part3", "part6"]
