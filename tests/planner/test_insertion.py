"""The holding hand is closed on the base through the steps: a holding grasp is clear of the
later parts' insertions only if the hand with its jaws at the grasp's width is (coal, the
boxes against the part, the reference)."""

import numpy as np
import pytest
from cad import box

from dualasm.collision import gripper_boxes
from dualasm.geometry import make_pose
from dualasm.planner._insertion import clear_of_insertions, insertion_poses
from dualasm.space import GASpace
from dualasm.task import load_task

ALONG = (0.0, 0.25, 0.5, 0.75, 1.0)
SHIM = (0.03, 0.003, 0.02)


@pytest.fixture(scope="module")
def shim_on_wall(tmp_path_factory):
    """A wall 7 mm thick and a shim 3 mm thick that goes down flush against its face."""
    root = tmp_path_factory.mktemp("shim")
    box((0.08, 0.007, 0.06), (0, 0, 0)).export(root / "wall.stl")
    box(SHIM, (0, 0, 0)).export(root / "shim.stl")
    (root / "t.toml").write_text(
        """name = "shim"
[[parts]]
name = "wall"
mesh = "wall.stl"
start = { xyz = [0.33, 0.16, 0.0035], rpy_deg = [90, 0, 0] }
[[parts]]
name = "shim"
mesh = "shim.stl"
start = { xyz = [0.30, -0.18, 0.0015], rpy_deg = [90, 0, 0] }
[[steps]]
part = "shim"
pose = { xyz = [0.0, 0.005, 0.02] }
removal = [0.0, 0.0, 1.0]
insert_distance = 0.03
"""
    )
    return load_task(root / "t.toml")


def _closed_hand_clear(task, gripper, grasps, g: int) -> bool:
    import coal

    shim = coal.Box(*SHIM)
    boxes = gripper_boxes(gripper, grasps.width[g : g + 1], 0.0)[0]
    for T_part in insertion_poses(task, "shim", ALONG):
        t_part = coal.Transform3s(T_part[:3, :3], T_part[:3, 3])
        for centre, half in boxes:
            T = grasps.T_part_tcp[g] @ make_pose(np.eye(3), centre)
            request, result = coal.CollisionRequest(), coal.CollisionResult()
            t_box = coal.Transform3s(T[:3, :3], T[:3, 3])
            if coal.collide(coal.Box(*(2 * half)), t_box, shim, t_part, request, result):
                return False
    return True


def test_a_holding_grasp_clears_the_later_parts_with_its_jaws_closed_on_the_base(shim_on_wall, nextage):
    task = shim_on_wall
    gripper = nextage.arm("left").gripper
    grasps = GASpace.build(task, gripper).grasps["wall"].with_flips()
    clear = clear_of_insertions(task, gripper, grasps, ALONG)
    assert 0 < clear.sum() < len(clear)
    across = np.flatnonzero(np.abs(grasps.width - 0.007) < 1e-4)  # pinching the wall's two faces
    assert len(across)
    reference = np.array([_closed_hand_clear(task, gripper, grasps, g) for g in range(len(clear))])
    assert not reference[across].all()  # some pinch the wall where the shim goes down
    assert np.array_equal(clear, reference)
