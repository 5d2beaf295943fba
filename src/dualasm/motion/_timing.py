"""Time parametrisation: waypoints at most ``max_step`` apart in every joint, timed so no joint
exceeds its velocity or acceleration limit (a trapezoidal profile on each straight stretch,
at rest at the stretch's ends)."""

from __future__ import annotations

import itertools

import numpy as np

from ..geometry import Array
from ._rrt import edge_states


def densify(path: Array, max_step: float) -> Array:
    """Insert states so successive waypoints differ by at most ``max_step`` in every joint."""
    path = np.asarray(path, dtype=float)
    return np.vstack([path[:1]] + [edge_states(a, b, max_step) for a, b in itertools.pairwise(path)])


def time_path(path: Array, velocity: Array, acceleration: float, max_step: float) -> tuple[Array, Array]:
    """Times ``(m,)`` [s] and waypoints ``(m, d)`` for a path of straight stretches ``(k, d)``.
    ``velocity (d,)`` [rad/s] and ``acceleration`` [rad/s^2] bound every joint."""
    path = np.asarray(path, dtype=float)
    velocity = np.broadcast_to(np.asarray(velocity, dtype=float), path.shape[1:])
    times, states, t0 = [np.zeros(1)], [path[:1]], 0.0
    for a, b in itertools.pairwise(path):
        n = max(1, int(np.ceil(np.max(np.abs(b - a)) / max_step)))
        s = np.linspace(0.0, 1.0, n + 1)[1:]  # fraction of the stretch (as densify places them)
        # the slowest joint sets the pace: its distance at its own limits
        v = float(np.min(velocity / np.maximum(np.abs(b - a), 1e-12)))  # stretch fractions per second
        acc = float(np.min(acceleration / np.maximum(np.abs(b - a), 1e-12)))
        t = _trapezoid_times(s, v, acc)
        times.append(t0 + t)
        states.append(a + s[:, None] * (b - a))
        t0 += t[-1]
    return np.concatenate(times), np.vstack(states)


def _trapezoid_times(s: Array, v: float, a: float) -> Array:
    """Times at which a rest-to-rest trapezoidal profile of peak speed v and acceleration a
    passes the fractions ``s`` of a unit stretch."""
    ramp = v * v / a  # distance spent speeding up and slowing down together
    if ramp >= 1.0:  # triangular: never reaches v
        v = np.sqrt(a)
        ramp = 1.0
    t_ramp = v / a
    total = 2 * t_ramp + (1.0 - ramp) / v
    d_ramp = ramp / 2
    return np.where(
        s <= d_ramp,
        np.sqrt(2 * s / a),
        np.where(
            s <= 1.0 - d_ramp, t_ramp + (s - d_ramp) / v, total - np.sqrt(2 * np.maximum(1.0 - s, 0.0) / a)
        ),
    )
