"""Where each arm reaches the table from above (IK), and start layouts inside it."""

import numpy as np
import pytest

from dualasm.precedence import ReachMap, reach_layout
from dualasm.precedence._reach import _top_down
from dualasm.precedence._task import GAP
from dualasm.robot import solve_ik


@pytest.fixture(scope="module")
def reach(nextage):
    return ReachMap.measure(nextage, "left"), ReachMap.measure(nextage, "right")


def test_top_down_frames_are_rotations_pointing_down():
    T = _top_down(np.array([0.3]), np.array([-0.1]), 0.05)[0]
    for frame in T:
        R = frame[:3, :3]
        assert np.allclose(R.T @ R, np.eye(3)) and np.isclose(np.linalg.det(R), 1.0)
        assert np.allclose(R[:, 0], [0, 0, -1])  # the approach axis


def test_the_arms_reach_mirror_images_of_the_table(reach):
    left, right = reach
    assert left.reached.sum() > 50  # a region, not a few cells
    assert np.all(left.cells[:, 1] > -0.1) and np.all(right.cells[:, 1] < 0.1)  # each on its own side
    mirrored = right.reached[:, ::-1]  # the robot is symmetric about y = 0 (ys symmetric too)
    assert np.mean(mirrored == left.reached) > 0.98


def test_a_reached_cell_is_reached_by_ik_and_a_far_one_is_not(nextage, reach):
    left = reach[0]
    inside = left.cells[len(left.cells) // 2]
    T = _top_down(inside[:1], inside[1:], nextage.config.table.height + 0.03)[0]
    assert solve_ik(nextage, "left", T, rng=np.random.default_rng(1)).success.mean() >= 0.5
    assert not left.contains(np.array([[0.9, 0.2], [0.3, -0.45]])).any()


def test_a_layout_in_reach_keeps_every_corner_reached_and_parts_apart(reach):
    footprints = [np.array([0.15, 0.02]), *[np.array([0.03, 0.05])] * 4]
    spots = reach_layout(footprints, reach)
    assert spots is not None
    for k, (c, f) in enumerate(zip(spots, footprints, strict=True)):
        arm = reach[0] if k == 0 else reach[1]
        corners = c + np.array([[-1, -1], [1, -1], [-1, 1], [1, 1]]) * f / 2
        assert arm.contains(corners).all(), k
        for d, g in zip(spots[:k], footprints[:k], strict=True):
            assert np.any(np.abs(c - d) >= (f + g) / 2 + GAP - 1e-9), (k, "too close")
    assert reach_layout([np.array([0.6, 0.6]), np.array([0.03, 0.03])], reach) is None  # too big to reach


def test_init_made_tasks_start_where_their_arms_reach(reach):
    from dualasm.task import load_task

    for name in ("fabrica-beam", "fabrica-gamepad", "fabrica-plumbers-block"):
        task = load_task(name)
        for k, p in enumerate(task.parts):
            v = p.part.mesh.vertices @ p.T_table_start[:3, :3].T + p.T_table_start[:3, 3]
            lo, hi = v[:, :2].min(axis=0), v[:, :2].max(axis=0)
            corners = np.array([[lo[0], lo[1]], [hi[0], lo[1]], [lo[0], hi[1]], [hi[0], hi[1]]])
            assert (reach[0] if k == 0 else reach[1]).contains(corners).all(), (name, p.name)
