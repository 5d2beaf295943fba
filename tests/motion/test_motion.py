import dataclasses
import itertools

import numpy as np
import pytest

from dualasm.collision import ExactChecker
from dualasm.motion import (
    ArmCheck,
    RrtConfig,
    cartesian_line,
    densify,
    edge_states,
    linear_move,
    ompl_plan,
    path_length,
    rrt_connect,
    shortcut,
    time_path,
)

#: Bounded by iterations, not by the clock, so results do not depend on the machine's speed.
DETERMINISTIC = RrtConfig(max_iterations=2000, time_limit=600.0)


class Disc:
    """A toy 2-D check: the unit square minus a disc, for the planner's own logic."""

    causes = ("collision",)

    def __call__(self, q):
        return (np.linalg.norm(np.atleast_2d(q) - 0.5, axis=1) < 0.3).astype(np.int8)


def test_rrt_connect_goes_around_an_obstacle():
    check = Disc()
    r = rrt_connect(
        np.array([0.1, 0.5]),
        np.array([0.9, 0.5]),
        check=check,
        sample=lambda rng: rng.uniform(0, 1, 2),
        rng=np.random.default_rng(0),
        config=RrtConfig(step=0.1, resolution=0.01),
    )
    assert r.solved and np.allclose(r.path[0], [0.1, 0.5]) and np.allclose(r.path[-1], [0.9, 0.5])
    for a, b in zip(r.path[:-1], r.path[1:], strict=True):
        assert not check(edge_states(a, b, 0.01)).any()
    assert r.stats.rejected["collision"] > 0
    bad = rrt_connect(
        np.array([0.5, 0.5]),
        np.array([0.9, 0.5]),
        check=check,
        sample=lambda rng: rng.uniform(0, 1, 2),
        rng=np.random.default_rng(0),
    )
    assert not bad.solved and "start" in bad.reason


@pytest.fixture(scope="module")
def rings(held_scene):
    return held_scene("rings", 4, 0)


@pytest.fixture(scope="module")
def blocks(held_scene):
    return held_scene("blocks", 4, 1)


def _exactly_valid(queries, path):
    """Every interpolated state, re-checked with coal and the gravity constraint."""
    checker = queries.check.checker
    exact = ExactChecker(checker.robot, checker.model, checker.obstacles, checker.loads)
    states = np.vstack([path[:1]] + [edge_states(a, b, 0.02) for a, b in itertools.pairwise(path)])
    full = queries.check.full(states)
    assert exact.collision_free(full).all()
    if queries.gravity is not None:
        assert queries.gravity.ok(states).all()
    return states


@pytest.mark.parametrize("name", ["rings", "blocks"])
def test_paths_are_valid_when_rechecked_exactly(name, rings, blocks):
    q = {"rings": rings, "blocks": blocks}[name]
    solved = 0
    for i in range(len(q.starts)):
        r = rrt_connect(
            q.starts[i],
            q.goals[i],
            check=q.check,
            sample=q.check.sample,
            rng=np.random.default_rng(i),
            project=q.gravity.project,
            config=DETERMINISTIC,  # an iteration budget, not a wall-clock one: the same under load
        )
        if not r.solved:
            continue
        solved += 1
        _exactly_valid(q, r.path)
        smooth = shortcut(r.path, check=q.check, rng=np.random.default_rng(i))
        assert path_length(smooth) <= path_length(r.path) + 1e-12
        assert np.allclose(smooth[0], r.path[0]) and np.allclose(smooth[-1], r.path[-1])
        _exactly_valid(q, smooth)
    assert solved >= 2


def test_gravity_constraint_holds_at_175_degrees_on_every_state(blocks):
    g = blocks.gravity
    solved = [
        r
        for i in range(len(blocks.starts))
        if (
            r := rrt_connect(
                blocks.starts[i],
                blocks.goals[i],
                check=blocks.check,
                sample=blocks.check.sample,
                rng=np.random.default_rng(3),
                project=g.project,
                config=DETERMINISTIC,
            )
        ).solved
    ]
    assert solved, "no 175 deg query solved"
    states = _exactly_valid(blocks, solved[0].path)
    # independently of the constraint's own code: the plate's normal in the world, against gravity
    R = g.robot.tcp(blocks.check.full(states), g.side)[:, :3, :3] @ g.R_tcp_asm
    angle = np.degrees(np.arccos(np.clip((R @ g.removals[0]) @ [0.0, 0.0, -1.0], -1, 1)))
    assert np.all(angle > 175.0)


def test_same_seed_same_path(rings):
    kwargs = dict(
        check=rings.check, sample=rings.check.sample, project=rings.gravity.project, config=DETERMINISTIC
    )
    a = rrt_connect(rings.starts[1], rings.goals[1], rng=np.random.default_rng(5), **kwargs)
    b = rrt_connect(rings.starts[1], rings.goals[1], rng=np.random.default_rng(5), **kwargs)
    assert np.array_equal(a.path, b.path)


def _jacobian_matches_finite_differences(g, qs) -> None:
    for q in qs:
        h, J = g.jacobian(q)
        eps = 1e-6
        fd = np.array(
            [(g.margins(q + eps * e)[0] - g.margins(q - eps * e)[0]) / (2 * eps) for e in np.eye(len(q))]
        ).T
        assert np.allclose(h, g.margins(q)[0])
        assert np.allclose(J, fd, atol=1e-6)


def test_gravity_jacobian_matches_finite_differences(blocks):
    _jacobian_matches_finite_differences(blocks.gravity, blocks.starts[:3])


def test_projection_lands_on_the_constraint(blocks, rng):
    g = blocks.gravity
    raw = np.array([blocks.check.sample(rng) for _ in range(200)])
    assert g.ok(raw).mean() < 0.05  # a 5 deg cone: rejection sampling almost never hits it
    projected = [g.project(q) for q in raw]
    landed = np.array([p for p in projected if p is not None])
    assert len(landed) > 150 and g.ok(landed).all()


def test_ompl_backend_paths_are_valid(rings):
    # OMPL samples uniformly (no projection onto the gravity constraint): collisions only here
    free = dataclasses.replace(
        rings, check=ArmCheck(rings.check.checker, "left", rings.check.q_base), gravity=None
    )
    c = free.check
    # a budget of state checks, not of seconds: the same under load
    kwargs = dict(check=c, lower=c.lower, upper=c.upper, seed=0, config=DETERMINISTIC)
    r = ompl_plan(free.starts[0], free.goals[0], **kwargs)
    assert r.solved, r.reason
    _exactly_valid(free, r.path)
    again = ompl_plan(free.starts[0], free.goals[0], **kwargs)
    assert np.array_equal(again.path, r.path)  # seeded and bounded by counts: the same path


def test_linear_move_follows_the_line(nextage, rng):
    T0 = nextage.tcp(nextage.home, "right")[0]
    T1 = T0.copy()
    T1[:3, 3] += [0.05, 0.03, -0.12]
    r = linear_move(nextage, "right", nextage.home, T1, rng=rng)
    assert r.solved
    q = np.tile(nextage.home, (len(r.path), 1))
    q[:, nextage.arm_columns["right"]] = r.path
    p = nextage.tcp(q, "right")[:, :3, 3]
    d = T1[:3, 3] - T0[:3, 3]
    off_line = np.linalg.norm(np.cross(p - T0[:3, 3], d / np.linalg.norm(d)), axis=1)
    assert off_line.max() < 1.5e-3
    assert np.linalg.norm(p[-1] - T1[:3, 3]) < 1e-3
    assert np.abs(np.diff(r.path, axis=0)).max() < 0.1
    far = T0.copy()
    far[0, 3] += 1.0
    assert not linear_move(nextage, "right", nextage.home, far, rng=rng).solved


def test_cartesian_line_steps():
    T0, T1 = np.eye(4), np.eye(4)
    T1[:3, 3] = [0.1, 0.0, 0.0]
    poses = cartesian_line(T0, T1, step=0.005)
    assert len(poses) == 21 and np.abs(np.diff(poses[:, 0, 3])).max() <= 0.005 + 1e-12


def test_timing_respects_limits():
    path = np.array([[0.0, 0.0], [1.0, 0.5], [1.0, -0.5]])
    t, q = time_path(path, velocity=0.5, acceleration=1.0, max_step=0.02)
    assert np.all(np.diff(t) > 0) and np.abs(np.diff(q, axis=0)).max() <= 0.02 + 1e-12
    v = np.abs(np.diff(q, axis=0)) / np.diff(t)[:, None]
    assert v.max() <= 0.5 * 1.02  # the peak speed, within sampling
    assert np.allclose(q[0], path[0]) and np.allclose(q[-1], path[-1])
    assert len(densify(path, 0.02)) == len(q)


def _cone_gravity(blocks, threshold_deg: float):
    """The blocks scene's held tray with a block free in the upper half-space (its free cone, as
    ``with_free_cones`` finds it) instead of one removal direction."""
    from dualasm.geometry import directions, make_pose
    from dualasm.gravity import HeldGravity

    d = directions("icosphere2")
    cone = d[d[:, 2] > 0.05]
    g = blocks.gravity
    T = make_pose(g.R_tcp_asm, np.zeros(3))
    return HeldGravity(g.robot, g.side, T, cone, np.full(len(cone), threshold_deg), q_base=g.q_base)


def test_a_cones_jacobian_matches_finite_differences(blocks):
    g = _cone_gravity(blocks, 70.0)
    assert len(g.removals) > 50
    _jacobian_matches_finite_differences(g, blocks.starts[:3])


def test_projection_lands_inside_a_cone_constraint(blocks, rng):
    """Every direction of a half-space cone more than 70 deg from gravity (more rows than joints):
    the projection still lands."""
    g = _cone_gravity(blocks, 70.0)
    raw = np.array([blocks.check.sample(rng) for _ in range(100)])
    assert g.ok(raw).mean() < 0.05
    landed = np.array([p for p in (g.project(q) for q in raw) if p is not None])
    assert len(landed) > 60 and g.ok(landed).all()
    R = g.robot.tcp(blocks.check.full(landed), g.side)[:, :3, :3] @ g.R_tcp_asm
    world = R @ g.removals.T  # (n, 3, m): independently of the constraint's code
    assert np.degrees(np.arccos(np.clip(-world[:, 2], -1, 1))).min() > 70.0
    # the tray within 20 deg of level, give or take the cone's sampling (directions ~15 deg apart)
    assert np.degrees(np.arccos(R[:, 2, 2])).max() < 20.0 + 15.0


def test_a_straight_move_asks_coal_before_refusing_a_waypoint(
    nextage, model, rng, task_scene, random_configurations
):
    """The fast checker's spheres call some free configurations colliding; for a straight move
    (``confirm``) coal is asked again, so such a waypoint passes, and a colliding one still does
    not. (A dense grasp set on ``blocks`` lost two whole rounds of the search to a retreat refused
    this way: coal found no contact there.)"""
    from dualasm.collision import ExactChecker, FastChecker
    from dualasm.motion._checks import ArmCheck

    obstacles, attached = task_scene("blocks", rng)
    fast = FastChecker(nextage, model, obstacles, attached)
    q = random_configurations(3000, rng)
    f = fast.collision_free(q)
    pieces = ExactChecker(nextage, model, obstacles, attached).collision_free(q)
    meshes = ExactChecker(nextage, model, obstacles, attached, surfaces=True).collision_free(q)
    wrongly = np.flatnonzero(~f & pieces & meshes)
    hits = np.flatnonzero(~pieces)
    assert len(wrongly) and len(hits)
    for side in ("left", "right"):  # the arm's joints move, the other's stay at each q
        cols = nextage.arm_columns[side]
        for rows, expected in ((wrongly, 0), (hits, 2)):
            for k in rows[:5]:
                plain = ArmCheck(fast, side, q[k])
                confirmed = ArmCheck(fast, side, q[k], confirm=True)
                assert plain(q[k, cols][None])[0] == 2
                assert confirmed(q[k, cols][None])[0] == expected, (side, k)
