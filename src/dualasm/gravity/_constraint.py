"""The gravity constraint (DESIGN §4): a placed part stays seated while the angle between its
removal direction, turned into the world by the sub-assembly's orientation, and gravity
exceeds its threshold."""

from __future__ import annotations

import numpy as np

from ..geometry import Array

GRAVITY = np.array([0.0, 0.0, -1.0])
#: Standard gravity [m/s^2].
G = 9.80665
#: The time over which the acceleration a part feels is averaged [s].
FELT_WINDOW_S = 0.1


def sliding_threshold_deg(friction: float, margin_deg: float = 5.0) -> float:
    """The threshold [deg] that keeps a part seated on a contact with Coulomb ``friction``, for the
    gravity test over every free direction (cones): a part slides along a free direction once
    gravity comes within 90 deg - atan(friction) of it (a block on a tilted plate, a pin in a
    tilted hole alike); ``margin_deg`` above that, rounded to 0.1 deg."""
    return round(90.0 - float(np.degrees(np.arctan(friction))) + margin_deg, 1)


def removal_angles(R_world_asm: Array, removals: Array) -> Array:
    """Angles [deg] ``(n, m)`` between gravity and removal directions ``(m, 3)`` (assembly frame)
    for orientations ``(n, 3, 3)``."""
    d = np.einsum(
        "nij,mj->nmi", np.asarray(R_world_asm).reshape(-1, 3, 3), np.asarray(removals).reshape(-1, 3)
    )
    return np.degrees(np.arccos(np.clip(d @ GRAVITY, -1.0, 1.0)))


def gravity_ok(R_world_asm: Array, removals: Array, thresholds_deg: Array) -> np.ndarray:
    """``(n,) bool``: every removal direction beyond its threshold. With no removals, all pass."""
    removals = np.asarray(removals, dtype=float).reshape(-1, 3)
    R = np.asarray(R_world_asm).reshape(-1, 3, 3)
    if len(removals) == 0:
        return np.ones(len(R), dtype=bool)
    return np.all(removal_angles(R, removals) > np.asarray(thresholds_deg, dtype=float)[None], axis=1)


def felt_gravity(points: Array, times: Array) -> Array:
    """Unit directions ``(m, 3)`` of the gravity felt at points ``(m, 3)`` [m] that pass at
    ``times (m,)`` [s], moving straight between them and at rest before the first and after the
    last: g minus the points' acceleration, as the second difference of where they are
    :data:`FELT_WINDOW_S` / 2 before and after each time (the acceleration averaged over that
    window, the same for any sampling of the same motion; a still point feels plain gravity)."""
    points, times = np.asarray(points, dtype=float), np.asarray(times, dtype=float)
    h = 0.5 * FELT_WINDOW_S

    def at(t: Array) -> Array:
        return np.stack([np.interp(t, times, points[:, i]) for i in range(3)], axis=1)

    a = (at(times + h) - 2.0 * points + at(times - h)) / (h * h)
    felt = G * GRAVITY - a
    return felt / np.linalg.norm(felt, axis=1, keepdims=True)
