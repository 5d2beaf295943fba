"""Where each arm reaches the table from above (IK), and start layouts inside it."""

import numpy as np
import pytest

from dualasm.authoring import ReachMap, reach_layout
from dualasm.authoring._reach import _top_down
from dualasm.authoring._task import GAP
from dualasm.robot import Robot, solve_ik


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
            lo, hi = v[:, :2].min(axis=0) + 1e-4, v[:, :2].max(axis=0) - 1e-4  # the file rounds to 0.1 mm
            corners = np.array([[lo[0], lo[1]], [hi[0], lo[1]], [lo[0], hi[1]], [hi[0], hi[1]]])
            assert (reach[0] if k == 0 else reach[1]).contains(corners).all(), (name, p.name)


def test_headroom_keeps_a_fitting_part_clear_of_the_robot_at_home(nextage, model):
    """Where the headroom map says a box fits, coal finds it clear of the robot at home; the map
    is finite (limited) under each arm's hand at home, and unlimited far in front."""
    import trimesh

    from dualasm.authoring import Headroom
    from dualasm.collision import ExactChecker, Obstacle

    room = Headroom.measure(nextage)
    links = nextage.fk(nextage.home[None])[0]
    h = nextage.config.table.height
    for side in ("left", "right"):
        tcp = nextage.tcp(nextage.home[None], side)[0, :3, 3]
        assert room.under(tcp[None, :2], [0.04, 0.04])[0] < tcp[2] - h
    assert np.isinf(room.under(np.array([[0.6, 0.0]]), [0.04, 0.04])[0])
    footprint = np.array([0.04, 0.04])
    limited = np.argwhere(np.isfinite(room.height) & (room.height > 0.03))
    rng = np.random.default_rng(3)
    for i, j in limited[rng.choice(len(limited), 12, replace=False)]:
        centre = np.array([room.xs[i], room.ys[j]])
        top = float(room.under(centre[None], footprint)[0]) - 0.005
        box = trimesh.creation.box([*footprint, top])
        box.apply_translation([*centre, h + top / 2])
        obstacle = Obstacle("box", (box,), box)
        assert ExactChecker(nextage, model, [obstacle]).first_contact(links) is None, centre


def test_a_layout_with_headroom_keeps_tall_parts_out_from_under_the_arms(nextage, reach):
    from dualasm.authoring import Headroom

    room = Headroom.measure(nextage)
    footprints = [np.array([0.04, 0.04]), np.array([0.03, 0.03])]
    heights = [0.14, 0.14]  # taller than the room under either arm at home
    without = reach_layout(footprints, reach)
    spots = reach_layout(footprints, reach, heights, room)
    assert without is not None and spots is not None
    assert room.under(without[0][None], footprints[0])[0] < heights[0]  # the default spot is under the arm
    for c, f, top in zip(spots, footprints, heights, strict=True):
        assert room.under(c[None], f)[0] >= top


def test_another_tcp_or_table_height_is_measured_anew(nextage, reach, tmp_path):
    """The map is cached by what decides it: a config differing only in its TCP or table height
    (under the same robot name) does not read the other's map."""
    text = nextage.config.source.read_text()
    text = text.replace('urdf = "nextage.urdf"', f'urdf = "{nextage.config.urdf}"')
    for old, new in (
        ("height = -0.08", "height = 0.02"),
        ("tcp_xyz = [0.12, 0.0, 0.0]", "tcp_xyz = [0.20, 0.0, 0.0]"),
    ):
        assert old in text
        path = tmp_path / f"nextage-{len(new)}.toml"
        path.write_text(text.replace(old, new))
        other = ReachMap.measure(Robot.load(path), "left")
        assert other.reached.sum() != reach[0].reached.sum(), new
