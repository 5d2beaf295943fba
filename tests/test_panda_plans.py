"""`rings` and `fabrica-beam` on two Panda arms with their own hands (`panda-pair`): planned,
passed by the exact re-check and by the physics replay; the bundle carries the composed URDF and
its meshes, and its config loads the same robot without the arms' own URDFs."""

import json

import pytest

from dualasm.cli import main
from dualasm.robot import Robot
from dualasm.viz import Scene, key_waypoints


@pytest.mark.parametrize("name", ["rings-panda", "fabrica-beam-panda"])
def test_planned_checked_and_replayed_on_two_pandas(built_bundle, name, capsys):
    plan, folder = built_bundle(name)
    assert plan.robot.config.name == "panda-pair" and plan.robot.dof == 14
    assert main(["check", str(folder)]) == 0
    assert "the bundle passes every check" in capsys.readouterr().out
    assert main(["verify", str(folder)]) == 0
    out = capsys.readouterr().out
    assert "passed" in out and f"{len(plan.task.steps)} of {len(plan.task.steps)} seats kept" in out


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
    for side in ("left", "right"):  # inside each hand: its grey, not the black background or the warm table
        T = bundle.robot.tcp(first.q[None], side)[0]
        col, row = scene.project(T[:3, 3] - 0.07 * T[:3, 0])
        assert 0 <= col < 320 and 0 <= row < 240, side
        pixel = image[int(row), int(col)].astype(float)
        assert pixel.max() - pixel.min() < 20 and pixel[2] >= pixel[0] and pixel.mean() > 20, (side, pixel)
