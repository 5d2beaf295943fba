"""A mesh part's convex pieces: given in the task file (``pieces``), or decomposed with the
part's own ``decompose_threshold``, all uncached meshes of a task at once."""

import numpy as np
import pytest
import trimesh

from dualasm import DualasmError
from dualasm.parts import _mesh, save_pieces
from dualasm.task import load_task

BLOCK = ('builder = "block"', 'mesh = "l.stl"')
HIGHER = ("xyz = [0.0, 0.0, 0.012]", "xyz = [0.0, 0.0, 0.04]")  # the L on the plate, not in it


@pytest.fixture
def l_mesh(tmp_path, monkeypatch):
    monkeypatch.setenv("DUALASM_CACHE", str(tmp_path / "cache"))
    monkeypatch.setattr(_mesh, "_pieces_memo", {})
    mesh = trimesh.boolean.union(
        [trimesh.creation.box((0.06, 0.02, 0.02)), trimesh.creation.box((0.02, 0.02, 0.06))],
        engine="manifold",
    )
    mesh.apply_translation(-mesh.bounds[0] - [0.03, 0.01, 0.0])  # its frame on the table
    mesh.export(tmp_path / "l.stl")
    return mesh


def test_given_pieces_are_used_as_they_are(write_task, tmp_path, l_mesh, monkeypatch):
    a, b = trimesh.creation.box((0.06, 0.02, 0.02)), trimesh.creation.box((0.02, 0.02, 0.06))
    a.apply_translation([0.0, 0.0, 0.01])
    b.apply_translation([-0.02, 0.0, 0.03])
    save_pieces(tmp_path / "l_pieces.npz", [a, b])
    monkeypatch.setattr(_mesh, "_coacd", lambda m, t: pytest.fail("decomposed although pieces were given"))
    path = write_task((BLOCK[0], f'{BLOCK[1]}\npieces = "l_pieces.npz"'), HIGHER)
    part = load_task(path).part("block")
    assert part.pieces_file == (tmp_path / "l_pieces.npz").resolve()
    assert [len(p.vertices) for p in part.part.pieces] == [8, 8]
    assert np.allclose(part.part.pieces[1].bounds, b.bounds)


def test_pieces_as_a_mesh_file_of_bodies(write_task, tmp_path, l_mesh, monkeypatch):
    a, b = trimesh.creation.box((0.06, 0.02, 0.02)), trimesh.creation.box((0.02, 0.02, 0.06))
    a.apply_translation([0.0, 0.0, 0.01])
    b.apply_translation([-0.02, 0.0, 0.05])  # apart from a
    trimesh.util.concatenate([a, b]).export(tmp_path / "l_pieces.stl")
    monkeypatch.setattr(_mesh, "_coacd", lambda m, t: pytest.fail("decomposed although pieces were given"))
    part = load_task(write_task((BLOCK[0], f'{BLOCK[1]}\npieces = "l_pieces.stl"'), HIGHER)).part("block")
    assert len(part.part.pieces) == 2


def test_a_part_decomposes_with_its_own_threshold(write_task, l_mesh, monkeypatch):
    seen = []
    real = _mesh._coacd
    monkeypatch.setattr(_mesh, "_coacd", lambda m, t: seen.append(t) or real(m, t))
    load_task(write_task((BLOCK[0], f"{BLOCK[1]}\ndecompose_threshold = 0.02"), HIGHER))
    assert seen == [0.02]


@pytest.mark.parametrize(
    ("replacement", "pattern"),
    [
        (
            (BLOCK[0], f'{BLOCK[1]}\npieces = "nope.npz"'),
            r"parts\[1\]\.pieces.*nope\.npz: pieces file not found",
        ),
        ((BLOCK[0], f"{BLOCK[1]}\ndecompose_threshold = 2.0"), r"parts\[1\]\.decompose_threshold: found 2.0"),
        (
            (BLOCK[0], f'{BLOCK[0]}\npieces = "l.stl"'),
            r"parts\[1\]\.pieces.*no such key for a part made by a builder",
        ),
    ],
)
def test_bad_pieces_settings_are_named(write_task, l_mesh, replacement, pattern):
    with pytest.raises(DualasmError, match=pattern):
        load_task(write_task(replacement, HIGHER))
