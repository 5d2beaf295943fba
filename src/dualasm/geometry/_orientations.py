"""Orientation sets for the assembly space: directions from polyhedra and icospheres,
each turned into N rotation frames (z along the direction, N spins about it)."""

from __future__ import annotations

import numpy as np

from ..errors import DualasmError, did_you_mean
from ._se3 import Array, rot_z

_PHI = (1.0 + 5.0**0.5) / 2.0


def _unit(v: Array) -> Array:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _signs(n: int) -> Array:
    return np.array(np.meshgrid(*[[-1.0, 1.0]] * n, indexing="ij")).reshape(n, -1).T


def _cyclic(base: Array) -> Array:
    """All cyclic permutations of the coordinates of each row."""
    return np.concatenate([np.roll(base, k, axis=1) for k in range(3)])


def _tetrahedron() -> Array:
    return _unit(np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]]))


def _cube() -> Array:
    return _unit(_signs(3))


def _octahedron() -> Array:
    return np.concatenate([np.eye(3), -np.eye(3)])


def _icosahedron() -> Array:
    s = _signs(2)
    base = np.column_stack([np.zeros(4), s[:, 0], s[:, 1] * _PHI])
    return _unit(_cyclic(base))


def _dodecahedron() -> Array:
    s = _signs(2)
    base = np.column_stack([np.zeros(4), s[:, 0] / _PHI, s[:, 1] * _PHI])
    return _unit(np.concatenate([_signs(3), _cyclic(base)]))


def _icosphere(subdivisions: int) -> Array:
    import trimesh

    return _unit(trimesh.creation.icosphere(subdivisions=subdivisions).vertices)


#: Named direction sets and their sizes.
DIRECTION_SETS = {
    "tetrahedron": _tetrahedron,  # 4
    "cube": _cube,  # 8
    "octahedron": _octahedron,  # 6
    "icosahedron": _icosahedron,  # 12
    "dodecahedron": _dodecahedron,  # 20
    "icosphere1": lambda: _icosphere(1),  # 42
    "icosphere2": lambda: _icosphere(2),  # 162
    "icosphere3": lambda: _icosphere(3),  # 642
}
DEFAULT_SPINS = 6


def directions(name: str) -> Array:
    """Unit directions ``(n, 3)`` of a named set (see :data:`DIRECTION_SETS`)."""
    try:
        return DIRECTION_SETS[name]()
    except KeyError:
        raise DualasmError(
            f"orientation set {name!r} is unknown; {did_you_mean(name, DIRECTION_SETS)}"
        ) from None


def frames_along(d: Array) -> Array:
    """Right-handed rotation frames whose z axis is each unit direction ``d (n, 3)`` -> ``(n, 3, 3)``.

    The x axis is the component of world x (or world y, when d is near x) orthogonal to d.
    """
    d = _unit(np.atleast_2d(d))
    ref = np.where(np.abs(d[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    x = _unit(ref - np.sum(ref * d, axis=1, keepdims=True) * d)
    y = np.cross(d, x)
    return np.stack([x, y, d], axis=-1)


def orientation_set(name: str = "icosphere1", spins: int = DEFAULT_SPINS) -> Array:
    """Rotations ``(n_dirs * spins, 3, 3)``: per direction, ``spins`` turns about it."""
    if spins < 1:
        raise DualasmError(f"spins: found {spins}; expected an integer >= 1")
    frames = frames_along(directions(name))
    turns = rot_z(2.0 * np.pi * np.arange(spins) / spins)
    return (frames[:, None] @ turns[None]).reshape(-1, 3, 3)
