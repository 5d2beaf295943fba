"""Batched SE(3) helpers on homogeneous 4x4 arrays; batches lead: ``(..., 4, 4)``."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]


def make_pose(R: ArrayLike, p: ArrayLike) -> Array:
    """Poses from rotations ``(..., 3, 3)`` and translations ``(..., 3)`` -> ``(..., 4, 4)``."""
    R = np.asarray(R, dtype=float)
    p = np.asarray(p, dtype=float)
    shape = np.broadcast_shapes(R.shape[:-2], p.shape[:-1])
    T = np.zeros((*shape, 4, 4))
    T[..., :3, :3] = R
    T[..., :3, 3] = p
    T[..., 3, 3] = 1.0
    return T


def invert(T: ArrayLike) -> Array:
    """Inverse of rigid transforms ``(..., 4, 4)``."""
    T = np.asarray(T, dtype=float)
    Rt = np.swapaxes(T[..., :3, :3], -1, -2)
    return make_pose(Rt, -np.einsum("...ij,...j->...i", Rt, T[..., :3, 3]))


def transform_points(T: ArrayLike, points: ArrayLike) -> Array:
    """Apply ``T (..., 4, 4)`` to ``points (..., n, 3)``."""
    T = np.asarray(T, dtype=float)
    points = np.asarray(points, dtype=float)
    return points @ np.swapaxes(T[..., :3, :3], -1, -2) + T[..., None, :3, 3]


def rot_x(a: ArrayLike) -> Array:
    """Rotations about x by angles ``a (...)`` [rad] -> ``(..., 3, 3)``."""
    return _axis_rotation(a, 0)


def rot_y(a: ArrayLike) -> Array:
    """Rotations about y by angles ``a (...)`` [rad] -> ``(..., 3, 3)``."""
    return _axis_rotation(a, 1)


def rot_z(a: ArrayLike) -> Array:
    """Rotations about z by angles ``a (...)`` [rad] -> ``(..., 3, 3)``."""
    return _axis_rotation(a, 2)


def _axis_rotation(a: ArrayLike, axis: int) -> Array:
    a = np.asarray(a, dtype=float)
    c, s = np.cos(a), np.sin(a)
    R = np.zeros((*a.shape, 3, 3))
    i, j = (axis + 1) % 3, (axis + 2) % 3  # cyclic, so every rotation is right-handed
    R[..., axis, axis] = 1.0
    R[..., i, i] = c
    R[..., j, j] = c
    R[..., i, j] = -s
    R[..., j, i] = s
    return R


def rpy_to_matrix(rpy: ArrayLike) -> Array:
    """URDF roll-pitch-yaw (fixed axes x, y, z) ``(..., 3)`` [rad] -> R = Rz·Ry·Rx ``(..., 3, 3)``."""
    rpy = np.asarray(rpy, dtype=float)
    return rot_z(rpy[..., 2]) @ rot_y(rpy[..., 1]) @ rot_x(rpy[..., 0])


def matrix_to_rpy(R: ArrayLike) -> Array:
    """Inverse of :func:`rpy_to_matrix` ``(..., 3, 3)`` -> ``(..., 3)`` [rad]."""
    R = np.asarray(R, dtype=float)
    pitch = np.arcsin(np.clip(-R[..., 2, 0], -1.0, 1.0))
    roll = np.arctan2(R[..., 2, 1], R[..., 2, 2])
    yaw = np.arctan2(R[..., 1, 0], R[..., 0, 0])
    return np.stack([roll, pitch, yaw], axis=-1)


def axis_angle_to_matrix(axis: ArrayLike, angle: ArrayLike) -> Array:
    """Rodrigues: unit axes ``(..., 3)`` and angles ``(...)`` [rad] -> ``(..., 3, 3)``."""
    axis = np.asarray(axis, dtype=float)
    angle = np.asarray(angle, dtype=float)[..., None, None]
    K = skew(axis)
    eye = np.broadcast_to(np.eye(3), K.shape)
    return eye + np.sin(angle) * K + (1.0 - np.cos(angle)) * (K @ K)


def rotation_onto(a: ArrayLike, b: ArrayLike) -> Array:
    """The smallest rotation ``(3, 3)`` taking unit vector ``a`` onto unit vector ``b`` (half a
    turn about an axis across ``a`` when they are opposite)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    axis = np.cross(a, b)
    s, c = float(np.linalg.norm(axis)), float(np.dot(a, b))
    if s < 1e-12:
        if c > 0:
            return np.eye(3)
        across = np.cross(a, [1.0, 0.0, 0.0] if abs(a[0]) < 0.9 else [0.0, 1.0, 0.0])
        return axis_angle_to_matrix(across / np.linalg.norm(across), np.pi)
    return axis_angle_to_matrix(axis / s, np.arctan2(s, c))


def skew(v: ArrayLike) -> Array:
    """Cross-product matrices of vectors ``(..., 3)`` -> ``(..., 3, 3)``."""
    v = np.asarray(v, dtype=float)
    K = np.zeros((*v.shape[:-1], 3, 3))
    K[..., 0, 1], K[..., 0, 2] = -v[..., 2], v[..., 1]
    K[..., 1, 0], K[..., 1, 2] = v[..., 2], -v[..., 0]
    K[..., 2, 0], K[..., 2, 1] = -v[..., 1], v[..., 0]
    return K


def rotation_angle(Ra: ArrayLike, Rb: ArrayLike) -> Array:
    """Geodesic angle between rotations ``(..., 3, 3)`` [rad]."""
    Ra, Rb = np.asarray(Ra, dtype=float), np.asarray(Rb, dtype=float)
    tr = np.einsum("...ij,...ij->...", Ra, Rb)
    return np.arccos(np.clip((tr - 1.0) / 2.0, -1.0, 1.0))


def matrix_to_wxyz(R: ArrayLike) -> Array:
    """Unit quaternions ``(..., 4)``, ``wxyz`` (MuJoCo's and viser's order), of rotations
    ``(..., 3, 3)``."""
    from scipy.spatial.transform import Rotation

    R = np.asarray(R, dtype=float)
    xyzw = Rotation.from_matrix(R.reshape(-1, 3, 3)).as_quat()
    return np.roll(xyzw, 1, axis=-1).reshape((*R.shape[:-2], 4))


def pose_from_xyz_rpy(xyz: ArrayLike, rpy: ArrayLike) -> Array:
    """A pose from a translation [m] and URDF rpy [rad]."""
    return make_pose(rpy_to_matrix(rpy), xyz)
