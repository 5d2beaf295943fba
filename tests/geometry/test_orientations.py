import numpy as np
import pytest

from dualasm import DualasmError
from dualasm.geometry import DIRECTION_SETS, directions, orientation_set

PAPER_COUNTS = {
    "tetrahedron": 24,
    "cube": 48,
    "octahedron": 36,
    "icosahedron": 72,
    "dodecahedron": 120,
    "icosphere1": 252,
}


@pytest.mark.parametrize(("name", "count"), PAPER_COUNTS.items())
def test_paper_orientation_counts(name, count):
    assert len(orientation_set(name, spins=6)) == count


@pytest.mark.parametrize(("name", "n"), [("icosphere2", 162), ("icosphere3", 642)])
def test_finer_icospheres(name, n):
    assert len(directions(name)) == n


@pytest.mark.parametrize("name", DIRECTION_SETS)
def test_directions_are_distinct_units(name):
    d = directions(name)
    assert np.allclose(np.linalg.norm(d, axis=1), 1.0)
    gaps = np.linalg.norm(d[:, None] - d[None], axis=-1) + 10 * np.eye(len(d))
    assert gaps.min() > 0.05
    assert np.allclose(d.mean(axis=0), 0.0, atol=1e-9)  # every set is symmetric about the centre


@pytest.mark.parametrize("name", DIRECTION_SETS)
def test_frames_orthonormal_right_handed_z_along_direction(name):
    spins = 6
    R = orientation_set(name, spins)
    assert np.allclose(R @ np.swapaxes(R, 1, 2), np.eye(3), atol=1e-12)
    assert np.allclose(np.linalg.det(R), 1.0)
    z = R[:, :, 2].reshape(-1, spins, 3)
    assert np.allclose(z, directions(name)[:, None, :])
    # the spins about each direction are distinct and evenly spaced
    x = R[:, :, 0].reshape(-1, spins, 3)
    cos = np.einsum("dsi,dsi->ds", x, np.roll(x, -1, axis=1))
    assert np.allclose(cos, np.cos(2 * np.pi / spins))


def test_unknown_set_names_the_valid_ones():
    with pytest.raises(DualasmError, match=r"did you mean 'icosahedron'.*valid: cube"):
        orientation_set("icosahedra")
