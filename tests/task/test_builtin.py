import itertools

import numpy as np
import pytest
import trimesh

from dualasm.authoring import ReachMap
from dualasm.geometry import transform_points
from dualasm.robot import Robot
from dualasm.task import builtin_tasks, load_task

NAMES = sorted(builtin_tasks())


def test_the_builtin_tasks_exist():
    assert set(NAMES) >= {"rings", "blocks", "peg", "bearing", "wheel", "regrasp"}
    assert set(NAMES) >= {"fabrica-beam", "fabrica-car", "fabrica-gamepad", "fabrica-plumbers-block"}


@pytest.mark.parametrize("name", NAMES)
def test_builtin_task_parts_are_sound(name):
    task = load_task(name)
    assert task.name == name
    for p in task.parts:
        assert p.part.mesh.is_watertight and p.part.volume > 0 and p.part.mass > 0
        # settled: resting on the table top
        low = transform_points(p.T_table_start, p.part.mesh.vertices)[:, 2].min()
        assert abs(low) < 1e-9


@pytest.mark.parametrize("name", NAMES)
def test_assembled_parts_do_not_overlap(name, rng):
    task = load_task(name)
    placed = [(p.part, task.T_asm_part(p.name)) for p in task.parts]
    for (a, Ta), (b, Tb) in itertools.combinations(placed, 2):
        # points sampled inside a, moved into b's frame, must not lie inside b (beyond 0.1 mm)
        pts = trimesh.sample.volume_mesh(a.mesh, 4000)
        in_b = transform_points(np.linalg.inv(Tb) @ Ta, pts)
        inside = in_b[b.mesh.contains(in_b)]
        if len(inside):
            depth = trimesh.proximity.signed_distance(b.mesh, inside)
            assert depth.max() < 1e-4, (a.name, b.name, depth.max())


@pytest.mark.parametrize("name", [n for n in NAMES if not n.startswith("fabrica-")])  # hand-written
def test_start_poses_in_reach_holding_part_left_others_right(name):
    task = load_task(name)
    if task.robot == "nextage":  # where DESIGN says NEXTAGE's arms reach the table
        for i, p in enumerate(task.parts):
            x, y = p.T_table_start[:2, 3]
            assert 0.22 <= x <= 0.40, p.name
            assert (0.06 <= y <= 0.30) if i == 0 else (-0.30 <= y <= -0.06), p.name
        return
    robot = Robot.load(task.robot)  # another robot: where IK reaches from above
    for i, p in enumerate(task.parts):
        side = "left" if i == 0 else "right"
        xy = p.T_table_start[:2, 3]
        assert ReachMap.measure(robot, side).contains(xy[None])[0], (p.name, side)
        assert (xy[1] > 0.05) if side == "left" else (xy[1] < -0.05), p.name


def test_rings_matches_the_paper_set_1():
    task = load_task("rings")
    assert [p.name for p in task.parts] == ["base", "ring1", "ring2"]
    assert all(s.threshold_deg == 90.0 for s in task.steps)
    removal = np.array([s.removal for s in task.steps])
    assert np.allclose(removal, [[0, 0, 1], [1, 0, 0]])


def test_blocks_uses_175_degrees():
    task = load_task("blocks")
    assert len(task.parts) == 5 and all(s.threshold_deg == 175.0 for s in task.steps)
