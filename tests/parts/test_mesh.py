"""CAD meshes: mended where a seam is open, decomposed once per distinct mesh (cached by
content and settings, in this process and in the cache folder)."""

import numpy as np
import pytest
import trimesh

from dualasm.errors import DualasmError
from dualasm.parts import Part, _mesh, decompose, mend


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("DUALASM_CACHE", str(tmp_path / "cache"))
    monkeypatch.setattr(_mesh, "_pieces_memo", {})
    return tmp_path / "cache"


def l_shape() -> trimesh.Trimesh:
    return trimesh.boolean.union(
        [trimesh.creation.box((0.06, 0.02, 0.02)), trimesh.creation.box((0.02, 0.02, 0.06))],
        engine="manifold",
    )


def test_a_mesh_is_decomposed_once_then_read_back(cache, monkeypatch):
    mesh = l_shape()
    calls = []
    real = _mesh._coacd
    monkeypatch.setattr(_mesh, "_coacd", lambda m, t: calls.append(t) or real(m, t))
    first = decompose(mesh, 0.05)
    again = decompose(mesh.copy(), 0.05)  # the same content: kept in this process
    assert len(calls) == 1 and len(first) >= 2
    assert len(list(cache.glob("pieces-*.npz"))) == 1
    monkeypatch.setattr(_mesh, "_pieces_memo", {})  # a new process: read from the cache folder
    monkeypatch.setattr(_mesh, "_coacd", lambda m, t: pytest.fail("decomposed again"))
    read = decompose(mesh, 0.05)
    for pieces in (again, read):
        assert len(pieces) == len(first)
        for a, b in zip(first, pieces, strict=True):
            assert np.array_equal(a.vertices, b.vertices) and np.array_equal(a.faces, b.faces)
    assert sum(p.volume for p in read) >= mesh.volume * 0.99  # the pieces cover the solid


def test_other_settings_or_another_shape_decompose_anew_a_moved_copy_does_not(cache, monkeypatch):
    calls = []
    real = _mesh._coacd
    monkeypatch.setattr(_mesh, "_coacd", lambda m, t: calls.append(t) or real(m, t))
    mesh = l_shape()
    first = decompose(mesh, 0.05)
    decompose(mesh, 0.1)
    moved = mesh.copy()
    moved.apply_translation([0.1, -0.2, 0.03])
    shifted = decompose(moved, 0.05)  # the same shape elsewhere: its pieces moved with it
    assert calls == [0.05, 0.1]
    for a, b in zip(first, shifted, strict=True):
        assert np.allclose(b.vertices - a.vertices, [0.1, -0.2, 0.03], atol=1e-12)
    stretched = mesh.copy()
    stretched.apply_scale([1.0, 1.0, 1.5])
    decompose(stretched, 0.05)
    assert calls == [0.05, 0.1, 0.05]


def test_several_meshes_decompose_together_as_each_alone(cache):
    a, b = l_shape(), l_shape()
    b.apply_scale([1.0, 2.0, 1.0])
    together = _mesh.decompose_all([a, b], 0.05, use_cache=False)
    _mesh._pieces_memo.clear()
    alone = [decompose(m, 0.05, use_cache=False) for m in (a, b)]
    for ps, qs in zip(together, alone, strict=True):
        assert len(ps) == len(qs)
        for p, q in zip(ps, qs, strict=True):
            assert np.array_equal(p.vertices, q.vertices)


def test_a_mesh_with_many_faces_is_simplified_only_when_the_shape_survives(monkeypatch):
    sphere = trimesh.creation.icosphere(subdivisions=6, radius=0.02)  # 81,920 faces
    small = _mesh.simplified(sphere)
    assert len(small.faces) <= _mesh.SIMPLIFY_FACES < len(sphere.faces)
    assert small.is_watertight and abs(small.volume / sphere.volume - 1) <= _mesh.SIMPLIFY_VOLUME
    few = l_shape()
    assert _mesh.simplified(few) is few  # few faces: decomposed as it is
    monkeypatch.setattr(_mesh, "SIMPLIFY_FACES", 20)
    ball = trimesh.creation.icosphere(subdivisions=3, radius=0.02)
    assert _mesh.simplified(ball) is ball  # 20 faces would lose more than the volume allowed


def soup(mesh: trimesh.Trimesh, jitter: float, seed: int = 0) -> trimesh.Trimesh:
    """Every face with its own vertices, each moved by up to ``jitter`` [m]: seams left open."""
    rng = np.random.default_rng(seed)
    v = mesh.vertices[mesh.faces].reshape(-1, 3) + rng.uniform(-jitter, jitter, (len(mesh.faces) * 3, 3))
    return trimesh.Trimesh(v, np.arange(len(v)).reshape(-1, 3), process=False)


def test_open_seams_are_closed_by_merging_vertices(tmp_path):
    box = trimesh.creation.box((0.04, 0.03, 0.02))
    broken = soup(box, 2e-7)
    assert not broken.is_watertight
    mended = mend(broken)
    assert mended.mesh.is_watertight and mended.mesh.volume == pytest.approx(box.volume, rel=1e-4)
    assert "merged vertices" in mended.steps[0]
    path = tmp_path / "box.stl"
    broken.export(path)  # trimesh's own merge on load (1e-8) leaves the seams open
    part = Part.from_mesh("box", path)
    assert part.mesh.is_watertight and part.volume == pytest.approx(box.volume, rel=1e-4)


def test_overlapping_closed_pieces_are_united_and_open_ones_dropped():
    a = trimesh.creation.box((0.04, 0.02, 0.02))
    b = trimesh.creation.box((0.02, 0.04, 0.02))
    stray = trimesh.Trimesh([[0.1, 0, 0], [0.11, 0, 0], [0.1, 0.01, 0]], [[0, 1, 2]])
    mended = mend(trimesh.util.concatenate([a, b, stray]))
    union = trimesh.boolean.union([a, b], engine="manifold")
    assert mended.mesh.is_watertight
    assert mended.mesh.volume == pytest.approx(union.volume, rel=1e-6)
    assert any("united 2" in s for s in mended.steps) and any("dropped 1 open" in s for s in mended.steps)


def test_holes_are_filled_and_said(tmp_path):
    """CAD exports come open: a box with a side missing, a cylinder without its top cap (a loop
    of 48 edges) are closed by fans from their rims, with their volumes, and it is said."""
    box = trimesh.creation.box((0.04, 0.03, 0.02))
    open_box = trimesh.Trimesh(box.vertices, box.faces[:-2])  # a whole side missing
    assert not open_box.is_watertight
    path = tmp_path / "open.stl"
    open_box.export(path)
    part = Part.from_mesh("open", path)
    assert part.mesh.is_watertight and part.volume == pytest.approx(box.volume, rel=1e-6)
    cylinder = trimesh.creation.cylinder(0.01, 0.03, sections=48)
    top = (np.abs(cylinder.face_normals[:, 2]) > 0.99) & (cylinder.triangles_center[:, 2] > 0)
    mended = mend(trimesh.Trimesh(cylinder.vertices, cylinder.faces[~top]))
    assert mended.mesh.is_watertight and mended.mesh.volume == pytest.approx(cylinder.volume, rel=1e-6)
    (step,) = mended.steps
    assert "filled 1 hole (the largest a loop of 48 edges, within 0.00 mm of a plane)" in step


def test_a_mesh_beyond_mending_is_refused_naming_the_file(tmp_path):
    sheet = trimesh.Trimesh([[0, 0, 0], [0.04, 0, 0], [0.04, 0.03, 0], [0, 0.03, 0]], [[0, 1, 2], [0, 2, 3]])
    path = tmp_path / "sheet.stl"  # a surface that closes round nothing
    sheet.export(path)
    with pytest.raises(DualasmError, match=r"sheet\.stl: mesh is not watertight"):
        Part.from_mesh("sheet", path)


def test_a_closed_file_pinched_by_merging_its_vertices_is_read_as_it_is(tmp_path):
    """Two boxes sharing an edge, each with its own vertices there: closed as written; merged,
    that edge has four faces and the surface is no longer a closed manifold. Read with its own
    vertices, the twins moved 2 um apart, it stays closed through an STL file too."""
    a = trimesh.creation.box((0.02, 0.02, 0.02))
    b = trimesh.creation.box((0.02, 0.02, 0.02))
    b.apply_translation((0.02, 0.02, 0.0))  # touching a along one edge
    both = trimesh.util.concatenate([a, b])
    path = tmp_path / "pinched.obj"
    both.export(path)
    merged = trimesh.load_mesh(path, process=True)
    assert not merged.is_watertight
    part = Part.from_mesh("pinched", path)
    assert part.mesh.is_watertight and part.volume == pytest.approx(2 * a.volume, rel=1e-3)
    again = tmp_path / "again.stl"  # as a bundle writes it: STL keeps no vertex indices
    part.mesh.export(again)
    assert Part.from_mesh("again", again).mesh.is_watertight
    assert np.abs(part.mesh.vertices - both.vertices).max() <= 2.01e-6  # moved 2 um at most


def test_a_failing_decomposition_worker_is_a_clear_error(cache, monkeypatch):
    import sys

    a, b = l_shape(), l_shape()
    b.apply_scale([1.0, 2.0, 1.0])
    monkeypatch.setattr(sys, "executable", "/bin/false")  # every worker exits 1 at once
    monkeypatch.setattr(_mesh.os, "cpu_count", lambda: 2)
    with pytest.raises(DualasmError, match=r"convex decomposition of mesh \d failed \(exit 1\)"):
        _mesh.decompose_all([a, b], 0.05, use_cache=False)


def _shuffled(mesh: trimesh.Trimesh, rng: np.random.Generator) -> trimesh.Trimesh:
    """The same solid with its vertices listed in another order."""
    order = rng.permutation(len(mesh.vertices))
    where = np.argsort(order)
    return trimesh.Trimesh(mesh.vertices[order], where[mesh.faces], process=False)


def test_turned_and_mirrored_copies_are_decomposed_once(cache, monkeypatch):
    from scipy.spatial.transform import Rotation

    from dualasm.parts._copies import same_shape

    calls = []
    real = _mesh._coacd
    monkeypatch.setattr(_mesh, "_coacd", lambda m, t: calls.append(t) or real(m, t))
    rng = np.random.default_rng(7)
    mesh = l_shape()
    turned = _shuffled(mesh, rng)
    R = Rotation.from_euler("xyz", [0.3, -1.1, 2.0]).as_matrix()
    turned.apply_transform(
        np.block([[R, np.array([[0.2], [0.1], [-0.05]])], [np.zeros((1, 3)), np.ones((1, 1))]])
    )
    mirrored = mesh.copy()
    mirrored.apply_transform(np.diag([-1.0, 1.0, 1.0, 1.0]))
    mirrored.invert()  # outward faces again
    first, second, third = _mesh.decompose_all([mesh, turned, mirrored], 0.05)
    assert calls == [0.05]  # one decomposition for the three
    for copy, pieces in ((turned, second), (mirrored, third)):
        assert len(pieces) == len(first)
        assert sum(p.volume for p in pieces) == pytest.approx(sum(p.volume for p in first), rel=1e-9)
        inside = trimesh.Trimesh(np.vstack([p.vertices for p in pieces])).convex_hull
        assert inside.contains(copy.vertices * 0.999 + copy.vertices.mean(axis=0) * 0.001).all()
    # a copy with one vertex moved by 0.2 mm is another shape
    v = np.asarray(mesh.vertices) - np.asarray(mesh.vertices).mean(axis=0)
    moved = v.copy()
    moved[0] += 2e-4
    assert same_shape(v, v @ R.T) is not None and same_shape(v, moved) is None


def test_the_decomposition_reports_each_new_shape_done_and_nothing_for_a_cached_one(cache):
    a, b = l_shape(), l_shape()
    b.apply_scale([1.0, 1.0, 1.5])  # another shape
    heard = []
    pieces = _mesh.decompose_all([a, b], progress=lambda done, total: heard.append((done, total)))
    assert heard == [(0, 2), (1, 2), (2, 2)] and all(len(p) >= 2 for p in pieces)
    heard.clear()
    _mesh.decompose_all([b], progress=lambda done, total: heard.append((done, total)))
    assert heard == []  # nothing new to decompose


def test_an_early_decomposition_works_meanwhile_and_leaves_no_worker_when_abandoned(cache):
    a, b = l_shape(), l_shape()
    b.apply_scale([1.0, 1.0, 1.5])
    with _mesh.Decomposition([a, b], use_cache=False, early=True) as pending:
        processes = [p for _, p in pending.workers.running]
        folder = pending.workers.folder
        assert processes and folder.is_dir()  # begun before anyone waits
    assert all(p.returncode is not None for p in processes)  # stopped on leaving the block
    assert not folder.exists()
    with _mesh.Decomposition([a, b], use_cache=False, early=True) as pending:
        early = pending.wait()
        again = pending.wait()  # nothing left to wait for: the same pieces at once
    assert [len(p) for p in again] == [len(p) for p in early]
    for mesh, pieces in zip((a, b), early, strict=True):
        assert len(pieces) >= 2 and sum(p.volume for p in pieces) >= mesh.volume * 0.99  # cover it
