import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from dualasm.geometry import (
    axis_angle_to_matrix,
    invert,
    make_pose,
    matrix_to_rpy,
    rot_x,
    rot_y,
    rot_z,
    rpy_to_matrix,
    transform_points,
)

angle = st.floats(-np.pi, np.pi, allow_nan=False)
coord = st.floats(-1.0, 1.0, allow_nan=False)


@given(angle, angle, angle, coord, coord, coord)
def test_inverse_round_trip(r, p, y, a, b, c):
    T = make_pose(rpy_to_matrix([r, p, y]), [a, b, c])
    assert np.allclose(invert(T) @ T, np.eye(4), atol=1e-12)
    assert np.allclose(invert(invert(T)), T, atol=1e-12)


@given(angle, st.floats(-1.5, 1.5), angle)
def test_rpy_round_trip_away_from_gimbal_lock(r, p, y):
    R = rpy_to_matrix([r, p, y])
    assert np.allclose(rpy_to_matrix(matrix_to_rpy(R)), R, atol=1e-9)


@given(angle)
def test_axis_rotations_are_right_handed(a):
    for R, axis in ((rot_x(a), [1, 0, 0]), (rot_y(a), [0, 1, 0]), (rot_z(a), [0, 0, 1])):
        assert np.allclose(R, axis_angle_to_matrix(np.array(axis, float), a), atol=1e-12)
        assert np.isclose(np.linalg.det(R), 1.0)


def test_urdf_rpy_convention():
    # fixed axes: roll about x, then pitch about y, then yaw about z: R = Rz Ry Rx
    r, p, y = 0.3, -0.4, 1.1
    assert np.allclose(rpy_to_matrix([r, p, y]), rot_z(y) @ rot_y(p) @ rot_x(r))
    # pitch of +90 deg turns z onto +x
    assert np.allclose(rpy_to_matrix([0, np.pi / 2, 0]) @ [0, 0, 1], [1, 0, 0])


def test_batched_transform_points(rng):
    T = make_pose(rpy_to_matrix(rng.uniform(-3, 3, (5, 3))), rng.uniform(-1, 1, (5, 3)))
    pts = rng.uniform(-1, 1, (5, 7, 3))
    expected = np.array([[Ti[:3, :3] @ p + Ti[:3, 3] for p in P] for Ti, P in zip(T, pts, strict=True)])
    assert np.allclose(transform_points(T, pts), expected)


def test_wxyz_quaternions_in_mujoco_s_order_for_one_rotation_and_a_batch():
    import numpy as np

    from dualasm.geometry import matrix_to_wxyz, rot_z

    q = matrix_to_wxyz(rot_z(np.pi / 2))
    assert q.shape == (4,) and np.allclose(q, [np.cos(np.pi / 4), 0, 0, np.sin(np.pi / 4)])
    batch = matrix_to_wxyz(rot_z(np.array([[0.0, np.pi], [np.pi / 3, -np.pi / 3]])))
    assert batch.shape == (2, 2, 4) and np.allclose(batch[0, 0], [1, 0, 0, 0])
    assert np.allclose(np.abs(batch[0, 1]), [0, 0, 0, 1]) and np.allclose(np.linalg.norm(batch, axis=-1), 1)
