"""`rings` and `fabrica-beam` on two Panda arms with their own hands (`panda-pair`): the bundle
carries the composed URDF and its meshes, its config loads the same robot without the arms' own
URDFs, and both arms are drawn (planned, checked and replayed: `test_robot_plans.py`)."""

import json

from dualasm.robot import Robot
from dualasm.viz import Scene, key_waypoints


def test_the_bundle_holds_the_composed_robot(built_bundle):
    plan, folder = built_bundle("rings-panda")
    data = json.loads((folder / "plan.json").read_text())
    assert data["robot"]["urdf"] == "robot/panda-pair.urdf"
    urdf = folder / data["robot"]["urdf"]
    assert urdf.read_bytes() == plan.robot.config.urdf.read_bytes()
    for mesh in ("visual/hand.dae", "collision/link5.stl"):
        assert (folder / "robot/example-robot-data/robots/panda_description/meshes" / mesh).is_file()
    again = Robot.load(folder / data["robot"]["config"])
    assert not again.config.composed and again.config.urdf == urdf.resolve()
    assert again.joint_names == plan.robot.joint_names


def test_the_render_draws_both_pandas(built_bundle):
    from dualasm.plan import read_bundle

    bundle = read_bundle(built_bundle("rings-panda")[1])
    scene = Scene(bundle, 320, 240)
    first = key_waypoints(bundle)[0]
    image = scene.render(first)
    assert image.shape == (240, 320, 3) and image.std() > 10
    # inside each hand: its cool grey (light in its shading), not the black background, the warm
    # table or a part's saturated colour
    for side in ("left", "right"):
        T = bundle.robot.tcp(first.q[None], side)[0]
        col, row = scene.project(T[:3, 3] - 0.07 * T[:3, 0])
        assert 0 <= col < 320 and 0 <= row < 240, side
        pixel = image[int(row), int(col)].astype(float)
        grey = pixel.max() - pixel.min() < 0.15 * pixel.max()
        assert grey and pixel[2] >= pixel[0] and pixel.mean() > 20, (side, pixel)
