"""Every malformed task file is a DualasmError naming the file and the key."""

import numpy as np
import pytest
import trimesh

from dualasm import DualasmError
from dualasm.task import load_task

BAD = {
    "cones not a boolean": (
        ('robot = "nextage"\n', 'robot = "nextage"\n[gravity]\ncones = "yes"\n'),
        r"gravity\.cones.*true/false",
    ),
    "missing mesh": (('builder = "block"', 'mesh = "nope.stl"'), r"parts\[1\]\.mesh.*not found"),
    "unknown step part": (('part = "block"', 'part = "blok"'), r"steps\[0\]\.part.*did you mean 'block'"),
    "duplicate name": (('name = "block"', 'name = "plate"'), r"parts\[1\]\.name.*unique"),
    "zero removal": (
        ("removal = [0.0, 0.0, 1.0]", "removal = [0.0, 0.0, 0.0]"),
        r"steps\[0\]\.removal.*non-zero",
    ),
    "assembled overlap": (
        ("xyz = [0.0, 0.0, 0.012]", "xyz = [0.0, 0.0, 0.0]"),
        r"steps.*'plate' and 'block' collide: one reaches 12.00 mm into the other",
    ),
    "unstable start": (
        ("rpy_deg = [0, 0, 0]", "rpy_deg = [30, 0, 0]"),
        r"parts\[1\]\.start.*would not rest.*nearest stable placement rpy_deg = \[0\.0, 0\.0, 0\.0\]",
    ),
    "overlapping starts": (
        ("xyz = [0.30, -0.15, 0.0]", "xyz = [0.31, 0.17, 0.0]"),
        r"start.*'plate' and 'block' overlap",
    ),
    "wrong type vector": (
        ("removal = [0.0, 0.0, 1.0]", 'removal = "up"'),
        r"steps\[0\]\.removal: found 'up'; expected an array",
    ),
    "wrong type number": (
        ('builder = "block"', 'builder = "block"\nmass = "heavy"'),
        r"parts\[1\]\.mass: found 'heavy'; expected a number",
    ),
    "unknown key": (("removal =", "remvoal ="), r"steps\[0\]\.remvoal: unknown key; did you mean 'removal'"),
    "unknown top key": (
        ('robot = "nextage"', 'robots = "nextage"'),
        r"robots: unknown key; did you mean 'robot'",
    ),
    "unknown builder": (
        ('builder = "block"', 'builder = "blok"'),
        r"parts\[1\]\.builder.*did you mean 'block'",
    ),
    "negative insert": (
        ("removal = [0.0, 0.0, 1.0]", "removal = [0.0, 0.0, 1.0]\ninsert_distance = -0.1"),
        r"insert_distance: found -0.1; expected a positive number",
    ),
    "threshold out of range": (
        ("removal = [0.0, 0.0, 1.0]", "removal = [0.0, 0.0, 1.0]\nthreshold_deg = 200"),
        r"threshold_deg: found 200.0; expected a number in \[0.0, 180.0\]",
    ),
    "base as step": (('part = "block"', 'part = "plate"'), r"steps\[0\]\.part.*other than the base"),
    "fractional sides": (
        ('builder = "block"', 'builder = "ring"\nparams = { sides = 2.5 }'),
        r"parts\[1\]\.builder.*sides: found 2.5; expected a whole number of sides from 3 to 256",
    ),
    "no sides": (
        ('builder = "block"', 'builder = "bolt"\nparams = { sides = 0 }'),
        r"parts\[1\]\.builder.*sides: found 0",
    ),
    "zero radius": (
        ('builder = "block"', 'builder = "bolt"\nparams = { shank_radius = 0.0 }'),
        r"parts\[1\]\.builder.*shank_radius: found 0.0; expected a size in metres",
    ),
    "negative size": (
        ('builder = "block"', 'builder = "block"\nparams = { size = [0.03, -0.03, 0.03] }'),
        r"size: found \[0.03, -0.03, 0.03\]; expected 3 sizes in metres",
    ),
    "huge density": (('builder = "block"', 'builder = "block"\ndensity = 1e308'), r"density: found 1e\+308"),
    "nan in a step pose": (
        ("xyz = [0.0, 0.0, 0.012]", "xyz = [0.0, nan, 0.012]"),
        r"steps\[0\]\.pose\.xyz.*finite",
    ),
    "huge insertion": (
        ("removal = [0.0, 0.0, 1.0]", "removal = [0.0, 0.0, 1.0]\ninsert_distance = 1e308"),
        r"insert_distance: found 1e\+308; expected a positive number <= 0.5",
    ),
}


@pytest.mark.parametrize("case", BAD)
def test_bad_task_is_a_clear_error(case, write_task):
    replacement, pattern = BAD[case]
    path = write_task(replacement)
    with pytest.raises(DualasmError, match=pattern) as info:
        load_task(path)
    assert str(path) in str(info.value)


def test_the_minimal_task_is_valid(write_task):
    task = load_task(write_task())
    assert [p.name for p in task.parts] == ["plate", "block"]


def test_non_watertight_mesh(write_task, tmp_path):
    sheet = trimesh.Trimesh([[0, 0, 0], [0.03, 0, 0], [0.03, 0.03, 0], [0, 0.03, 0]], [[0, 1, 2], [0, 2, 3]])
    sheet.export(tmp_path / "open.stl")  # a hole would be filled; a sheet closes nothing
    path = write_task(('builder = "block"', 'mesh = "open.stl"'))
    with pytest.raises(DualasmError, match=r"parts\[1\]\.mesh.*not watertight.*close its holes"):
        load_task(path)


def test_mesh_part_in_millimetres(write_task, tmp_path):
    trimesh.creation.box((30.0, 30.0, 30.0)).export(tmp_path / "cube_mm.stl")
    path = write_task(
        ('builder = "block"', 'mesh = "cube_mm.stl"\nmesh_scale = 0.001'),
        ("xyz = [0.0, 0.0, 0.012]", "xyz = [0.0, 0.0, 0.027]"),
    )
    block = load_task(path).part("block")
    assert np.isclose(block.part.volume, 0.03**3)
    # the box is centred on its origin: settling lifts it by half its height
    assert np.isclose(block.T_table_start[2, 3], 0.015)


def test_a_mesh_in_millimetres_without_a_scale_says_so(write_task, tmp_path):
    trimesh.creation.box((30.0, 30.0, 30.0)).export(tmp_path / "cube_mm.stl")
    path = write_task(('builder = "block"', 'mesh = "cube_mm.stl"'))
    with pytest.raises(DualasmError, match=r"parts\[1\]\.mesh.*30 m across.*mesh_scale = 0\.001"):
        load_task(path)


def test_a_start_pose_off_the_table_is_refused(write_task, capsys):
    from dualasm.cli import main

    path = write_task(("xyz = [0.30, -0.15, 0.0]", "xyz = [1.25, -0.15, 0.0]"))
    assert main(["show", str(path)]) == 2
    err = capsys.readouterr().err
    assert "parts[1].start: block at xy [1.25, -0.15] m reaches off the table" in err, err


def test_show_loads_the_robot_too(write_task, tmp_path, capsys):
    from dualasm.cli import main

    assert main(["show", str(write_task(('robot = "nextage"', 'robot = "nextag"')))]) == 2
    assert "nextag" in capsys.readouterr().err
    (tmp_path / "broken.toml").write_text('name = "broken"\nurdf = "nowhere.urdf"\n')
    assert main(["show", str(write_task(('robot = "nextage"', 'robot = "broken.toml"')))]) == 2
    assert "broken.toml" in capsys.readouterr().err


def test_missing_step_for_a_part(write_task):
    text_without_steps = write_task().read_text().split("[[steps]]")[0]
    path = write_task(text=text_without_steps)
    with pytest.raises(DualasmError, match=r"steps.*no step adding \['block'\]"):
        load_task(path)


def test_not_toml_and_unknown_task(write_task):
    with pytest.raises(DualasmError, match="not valid TOML"):
        load_task(write_task(text="name = [unclosed"))
    with pytest.raises(DualasmError, match="did you mean 'rings'"):
        load_task("ring")


def test_a_task_gives_the_assembly_space_it_needs(write_task):
    from dualasm.planner import PlanConfig
    from dualasm.task import load_task

    header = 'robot = "nextage"\n'
    task = load_task(write_task((header, header + '\n[space]\norientations = "icosphere2"\nspins = 6\n')))
    assert task.space == {"orientations": "icosphere2", "spins": 6}
    config = PlanConfig().for_task(task)
    assert config.space.orientations == "icosphere2" and config.space.spins == 6
    kept = PlanConfig().for_task(task, chosen=["orientations"])  # a setting the user gave wins
    assert kept.space.orientations == PlanConfig().space.orientations and kept.space.spins == 6
    with pytest.raises(DualasmError, match=r"space\.orientations: found 'icosphere9'; expected one of"):
        load_task(write_task((header, header + '\n[space]\norientations = "icosphere9"\n')))
    with pytest.raises(DualasmError, match=r"space\.turns: unknown key"):
        load_task(write_task((header, header + "\n[space]\nturns = 3\n")))


def test_a_task_gives_the_box_of_assembly_positions_it_needs(write_task):
    from dualasm.planner import PlanConfig
    from dualasm.task import load_task

    header = 'robot = "nextage"\n'
    box = "\n[space]\ncenter = [0.4, 0.0, 0.15]\nhalf_extent = [0.1, 0.2, 0.08]\npositions = 40\n"
    task = load_task(write_task((header, header + box)))
    assert task.space == {"center": (0.4, 0.0, 0.15), "half_extent": (0.1, 0.2, 0.08), "positions": 40}
    space = PlanConfig().for_task(task).space
    assert (
        space.center == (0.4, 0.0, 0.15) and space.half_extent == (0.1, 0.2, 0.08) and space.positions == 40
    )
    assert PlanConfig().for_task(task, chosen=["positions"]).space.positions == PlanConfig().space.positions
    for bad, match in [
        (
            "half_extent = [0.1, -0.2, 0.08]",
            r"space\.half_extent: found \[0\.1, -0\.2, 0\.08\]; expected three half",
        ),
        ("positions = 0", r"space\.positions: found 0; expected an integer in \[1, 1000\]"),
        ("center = [0.4, 0.0]", r"space\.center"),
    ]:
        with pytest.raises(DualasmError, match=match):
            load_task(write_task((header, header + f"\n[space]\n{bad}\n")))
