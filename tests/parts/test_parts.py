import numpy as np
import pytest
import trimesh

from dualasm import DualasmError
from dualasm.parts import BUILDERS, Part, build


@pytest.mark.parametrize("name", BUILDERS)
def test_builders_are_watertight_and_covered_by_convex_pieces(name):
    mesh, pieces = build(name)
    assert mesh.is_watertight and mesh.volume > 0
    assert all(p.is_convex and p.volume > 0 for p in pieces)
    union = trimesh.boolean.union(pieces, engine="manifold") if len(pieces) > 1 else pieces[0]
    assert np.isclose(union.volume, mesh.volume, rtol=1e-6)
    assert np.isclose(mesh.bounds[0, 2], 0.0)  # resting on z = 0 in its own frame


@pytest.mark.parametrize("name", BUILDERS)
def test_builders_fit_the_gripper(name):
    mesh, _ = build(name)
    assert np.sort(mesh.extents)[0] < 0.085


def test_ring_clearance_is_its_hole_minus_the_branch():
    mesh, _ = build("ring", {"hole_radius": 0.009})
    # points just inside the clear radius are free; a point past the hole's edge is material
    assert not mesh.contains([[0.0089, 0.0, 0.006], [0.0, -0.0089, 0.006]]).any()
    assert mesh.contains([[0.0, 0.0105, 0.006]]).all()


def test_mass_from_density_or_given():
    p = Part.from_builder("b", "block", {"size": [0.02, 0.03, 0.04]}, density=1000.0)
    assert np.isclose(p.mass, 1000.0 * 0.02 * 0.03 * 0.04)
    assert np.allclose(p.com, [0, 0, 0.02])
    q = Part.from_builder("b", "block", mass=0.5)
    assert q.mass == 0.5
    assert np.allclose(np.diag(q.inertia), 0.5 * (0.03**2 + 0.03**2) / 12)


def test_from_mesh_with_scale_and_decomposition(tmp_path):
    mesh, _ = build("slot")
    mesh.copy().apply_scale(1000.0).export(tmp_path / "slot_mm.stl")
    part = Part.from_mesh("slot", tmp_path / "slot_mm.stl", scale=0.001)
    assert np.isclose(part.volume, mesh.volume, rtol=1e-6)
    assert len(part.pieces) > 1  # concave: decomposed
    assert all(p.is_convex for p in part.pieces)
    # the pieces cover the mesh: points inside the part lie inside some piece
    pts = trimesh.sample.volume_mesh(part.mesh, 2000)
    inside = np.any([p.contains(pts) for p in part.pieces], axis=0)
    assert inside.mean() > 0.97
    convex = Part.from_mesh("b", _export(tmp_path, trimesh.creation.box((0.02, 0.02, 0.02))))
    assert len(convex.pieces) == 1


def _export(folder, mesh, name="m.stl"):
    path = folder / name
    mesh.export(path)
    return path


def test_bad_meshes(tmp_path):
    with pytest.raises(DualasmError, match="not found"):
        Part.from_mesh("x", tmp_path / "none.stl")
    with pytest.raises(DualasmError, match="not supported"):
        Part.from_mesh("x", tmp_path / "x.step")
    sheet = trimesh.Trimesh([[0, 0, 0], [0.02, 0, 0], [0.02, 0.02, 0], [0, 0.02, 0]], [[0, 1, 2], [0, 2, 3]])
    with pytest.raises(DualasmError, match="not watertight"):  # a sheet closes round nothing
        Part.from_mesh("x", _export(tmp_path, sheet, "open.stl"))


def test_unknown_builder_and_parameter():
    with pytest.raises(DualasmError, match="did you mean 'ring'"):
        build("rings")
    with pytest.raises(DualasmError, match="did you mean 'hole_radius'"):
        build("ring", {"hole_radus": 0.01})


def test_resting_faces_of_a_box_and_a_tall_peg():
    part = Part.from_builder("b", "block", {"size": [0.02, 0.03, 0.04]})
    assert len(part.resting.normals) == 6
    assert np.allclose(part.resting.heights[:2], 0.01)  # the lowest: on a 0.03 x 0.04 face
    assert np.allclose(np.abs(part.resting.normals[:2]), [1, 0, 0])
