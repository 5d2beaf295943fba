"""`rings` and `blocks` on Baxter (dualasm's gripper on its flanges), drawn (its own meshes and
the mounted boxes) both headless and in the viewer's page, and its bundle's URDF as planned
(planned, checked and replayed: `test_robot_plans.py`)."""

import numpy as np

from dualasm.plan import read_bundle
from dualasm.viz import Scene, key_waypoints
from dualasm.viz._poses import waypoints


def test_the_render_draws_baxter_and_its_mounted_grippers(built_bundle):
    bundle = read_bundle(built_bundle("rings-baxter")[1])
    scene = Scene(bundle, 320, 240)
    first = key_waypoints(bundle)[0]  # step 1's assembly pose: both hands in front of the chest
    image = scene.render(first)
    assert image.shape == (240, 320, 3) and image.std() > 10
    for side in ("left", "right"):  # inside each palm: the gripper's dark grey, not the background
        T = bundle.robot.tcp(first.q[None], side)[0]
        col, row = scene.project(T[:3, 3] - 0.08 * T[:3, 0])
        assert 0 <= col < 320 and 0 <= row < 240, side
        pixel = image[int(row), int(col)].astype(float)
        # grey with a touch of blue (MOUNT_RGBA), lit: not the black background, not the warm table
        assert pixel.max() - pixel.min() < 15 and pixel[2] > pixel[0] and 15 < pixel.mean() < 150, (
            side,
            pixel,
        )
    start = next(iter(waypoints(bundle)))  # at home, the arms spread wide
    assert np.abs(scene.render(start).astype(int) - image).mean() > 1


def test_the_bundle_urdf_is_the_robot_as_planned(built_bundle):
    """A tool that reads the bundle's URDF alone (RViz, MoveIt, another checker) sees dualasm's
    mounted hands, where the plan put them, and not Baxter's own fingers."""
    import json

    import yourdfpy

    from dualasm.robot import Robot

    plan, folder = built_bundle("rings-baxter")
    data = json.loads((folder / "plan.json").read_text())
    urdf = yourdfpy.URDF.load(str(folder / data["robot"]["urdf"]), build_scene_graph=False, load_meshes=False)
    links = {link.name: link for link in urdf.robot.links}
    for side in ("left", "right"):
        assert links[f"dualasm_{side}_palm"].collisions, side
        for name in plan.robot.config.arms[side].gripper.replaces:  # kept as links, without geometry
            assert not links[name].collisions and not links[name].visuals, name
    # the second finger follows the first, as it does in the plan
    mimic = {j.name: j.mimic for j in urdf.robot.joints}["dualasm_left_finger2_joint"]
    assert mimic is not None and mimic.joint == "dualasm_left_finger1_joint"
    # the palm's frame is the TCP the plan used
    joint = next(j for j in urdf.robot.joints if j.child == "dualasm_left_palm")
    assert np.allclose(joint.origin, plan.robot.arm("left").T_flange_tcp)
    # the bundle's config still loads the same robot, its mount made from the robot's own URDF
    again = Robot.load(folder / data["robot"]["config"])
    assert list(again.joint_names) == list(plan.robot.joint_names)
    assert (folder / "robot" / "baxter.urdf").is_file()
