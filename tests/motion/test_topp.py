"""Time-optimal timing along fixed paths: within the limits by finite differences, never slower
than stopping at every stretch, and as fast as TOPP-RA (toppra) on the same path; the gravity a
loose part feels as the hand accelerates it."""

import numpy as np
import pytest

from dualasm.gravity import GRAVITY, felt_gravity
from dualasm.motion import densify, time_optimal, time_path
from dualasm.motion._topp import _excess


def _random_paths(rng: np.random.Generator, count: int, dof: int) -> list[np.ndarray]:
    """Paths of 2-6 straight stretches with corners at random, and one that stands still."""
    paths = [np.cumsum(rng.uniform(-0.6, 0.6, (rng.integers(2, 7), dof)), axis=0) for _ in range(count)]
    return [*paths, np.zeros((2, dof))]


def test_within_the_limits_on_the_same_waypoints(rng):
    velocity = rng.uniform(0.3, 1.5, 4)
    paths = _random_paths(rng, 12, 4)
    for path, (t, q) in zip(paths, time_optimal(paths, velocity, 2.0, 0.02), strict=True):
        assert np.array_equal(q, densify(path, 0.02))  # only the times are new
        assert t[0] == 0.0 and np.all(np.diff(t) >= 0)
        speed, accel = _excess(t, q, velocity, 2.0)
        assert speed.max(initial=0) <= 1 + 1e-9 and accel.max(initial=0) <= 1 + 1e-9


def test_never_slower_than_stopping_and_much_faster_along_curves():
    velocity = np.full(3, 0.5)
    s = np.linspace(0.0, 1.0, 30)  # a curve as IK gives a straight hand move: short stretches
    curve = np.stack([0.3 * np.sin(2 * s), 0.2 * s, 0.1 * s**2], axis=1)
    corner = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]])
    optimal = time_optimal([curve, corner], velocity, 1.0, 0.02)
    rest = [time_path(p, velocity, 1.0, 0.02)[0][-1] for p in (curve, corner)]
    assert optimal[0][0][-1] < rest[0] / 2.5  # 29 stops fewer
    assert optimal[1][0][-1] <= rest[1]


def test_a_straight_stretch_takes_the_trapezoid():
    """One straight stretch: the fastest rest-to-rest motion is the trapezoid, 2.5 s for 1 rad at
    0.5 rad/s and 1 rad/s^2 (0.5 s up, 1.5 s cruising, 0.5 s down)."""
    [(t, _)] = time_optimal([np.array([[0.0], [1.0]])], np.array([0.5]), 1.0, 0.01)
    assert t[-1] == pytest.approx(2.5, rel=0.01)


def test_as_fast_as_toppra_on_a_smooth_path():
    ta = pytest.importorskip("toppra")
    import logging

    from toppra import algorithm, constraint

    logging.getLogger("toppra").setLevel(logging.ERROR)
    s = np.linspace(0.0, 1.0, 400)
    path = np.stack([0.8 * np.sin(2 * np.pi * s), 0.5 * np.cos(3 * np.pi * s) - 0.5, 1.2 * s**2], axis=1)
    velocity = np.array([0.5, 0.8, 1.0])
    [(t, _)] = time_optimal([path], velocity, 1.0, 0.02)
    arc = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))]
    limits = [
        constraint.JointVelocityConstraint(velocity),
        constraint.JointAccelerationConstraint(np.ones(3)),
    ]
    grid = np.linspace(0.0, arc[-1], 1000)
    reference = algorithm.TOPPRA(limits, ta.SplineInterpolator(arc, path), gridpoints=grid)
    assert t[-1] == pytest.approx(reference.compute_trajectory(0, 0).duration, rel=0.02)


def test_felt_gravity():
    times = np.linspace(0.0, 2.0, 41)
    still = felt_gravity(np.zeros((41, 3)), times)
    assert np.allclose(still, GRAVITY)
    a = 1.5  # m/s^2 along +x: inside the motion the point feels gravity tilted back by atan(a/g)
    felt = felt_gravity(np.c_[0.5 * a * times**2, np.zeros((41, 2))], times)
    tilt = np.degrees(np.arccos(felt[1:-1] @ GRAVITY))
    assert np.allclose(tilt, np.degrees(np.arctan(a / 9.80665)), atol=1e-6)
    assert np.all(felt[1:-1, 0] < 0)


def test_felt_gravity_does_not_depend_on_the_sampling(rng):
    """The same motion (straight between its waypoints) with points added on its stretches, as
    when another arm's waypoints are merged in: the same felt gravity at the first waypoints."""
    times = np.cumsum(rng.uniform(0.02, 0.2, 30))
    points = np.cumsum(rng.normal(0.0, 0.01, (30, 3)), axis=0)
    extra = np.sort(rng.uniform(times[0], times[-1], 50))
    both = np.concatenate([times, extra])
    order = np.argsort(both, kind="stable")
    dense = np.stack([np.interp(both[order], times, points[:, i]) for i in range(3)], axis=1)
    again = felt_gravity(dense, both[order])[np.argsort(order)[: len(times)]]
    assert np.allclose(again, felt_gravity(points, times), atol=1e-9)
