"""A step may leave out its removal direction (and insertion length): the task's meshes at their
assembled poses give it, as `dualasm init` would; a value the file gives wins."""

import re

import numpy as np
import pytest
import trimesh

from dualasm.errors import DualasmError
from dualasm.workflows import open_task


def _without(name: str, keys: tuple[str, ...], tmp_path):
    text = open_task(name).source.read_text()
    for key in keys:
        text = re.sub(rf"(?m)^{key} = .*\n", "", text)
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("name", ["rings", "peg", "blocks", "wheel", "bearing"])
def test_left_out_removals_are_the_hand_written_ones(name, tmp_path):
    given = open_task(name)
    inferred = open_task(_without(name, ("removal", "insert_distance"), tmp_path))
    for a, b in zip(given.steps, inferred.steps, strict=True):
        assert np.allclose(a.removal, b.removal), (name, a.part)
        assert b.inferred == ("removal", "insert_distance") and not a.inferred
        assert 0.02 <= b.insert_distance <= 0.1


def test_a_given_insertion_length_or_removal_wins(tmp_path):
    path = _without("blocks", ("removal",), tmp_path)  # the insertion lengths stay
    task = open_task(path)
    assert [s.insert_distance for s in task.steps] == [s.insert_distance for s in open_task("blocks").steps]
    assert all(s.inferred == ("removal",) for s in task.steps)
    text = path.read_text().replace(
        "insert_distance = 0.03", "removal = [0.0, 0.6, 0.8]\ninsert_distance = 0.03", 1
    )
    path.write_text(text)
    first = open_task(path).steps[0]
    assert np.allclose(first.removal, [0.0, 0.6, 0.8]) and first.inferred == ()


def test_a_part_that_cannot_go_on_by_a_straight_move_is_an_error_naming_the_step(tmp_path):
    def box(size, centre):
        m = trimesh.creation.box(size)
        m.apply_translation(centre)
        return m

    box((0.12, 0.08, 0.02), (0, 0, 0.01)).export(tmp_path / "plate.stl")
    box((0.02, 0.02, 0.02), (0, 0, 0.01)).export(tmp_path / "block.stl")
    cap = trimesh.boolean.difference(
        [box((0.04, 0.04, 0.03), (0, 0, 0.015)), box((0.0202, 0.0202, 0.0201), (0, 0, 0.01))],
        engine="manifold",
    )
    cap.export(tmp_path / "cap.stl")
    (tmp_path / "capped.toml").write_text(
        "\n".join(
            [
                'name = "capped"',
                '[[parts]]\nname = "plate"\nmesh = "plate.stl"\nstart = { xyz = [0.30, 0.18, 0.0] }',
                '[[parts]]\nname = "cap"\nmesh = "cap.stl"\nstart = { xyz = [0.25, -0.15, 0.0] }',
                '[[parts]]\nname = "block"\nmesh = "block.stl"\nstart = { xyz = [0.35, -0.15, 0.0] }',
                '[[steps]]\npart = "cap"\npose = { xyz = [0.0, 0.0, 0.02] }',  # the cap first, then
                '[[steps]]\npart = "block"\npose = { xyz = [0.0, 0.0, 0.02] }',  # the block under it
            ]
        )
    )
    with pytest.raises(DualasmError, match=r"steps\[1\]\.removal: not given, and block is not free"):
        open_task(tmp_path / "capped.toml")
