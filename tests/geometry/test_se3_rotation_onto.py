"""rotation_onto: the smallest rotation taking one unit vector onto another."""

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from dualasm.geometry import rotation_onto

unit = st.lists(st.floats(-1, 1), min_size=3, max_size=3).filter(lambda v: np.linalg.norm(v) > 0.1)


@given(unit, unit)
def test_it_takes_a_onto_b_and_is_a_rotation(a, b):
    a, b = np.array(a) / np.linalg.norm(a), np.array(b) / np.linalg.norm(b)
    R = rotation_onto(a, b)
    assert np.allclose(R @ a, b, atol=1e-9)
    assert np.allclose(R.T @ R, np.eye(3), atol=1e-9) and np.isclose(np.linalg.det(R), 1.0)
    # the smallest such rotation: its angle is the angle between them
    angle = np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1))
    assert np.isclose(angle, np.arccos(np.clip(a @ b, -1, 1)), atol=1e-6)


def test_opposite_and_equal_vectors():
    z = np.array([0.0, 0.0, 1.0])
    assert np.allclose(rotation_onto(z, z), np.eye(3))
    R = rotation_onto(z, -z)
    assert np.allclose(R @ z, -z) and np.isclose(np.linalg.det(R), 1.0)
