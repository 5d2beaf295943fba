"""The built-in Baxters: the URDF comes from the installed example-robot-data package, unedited.
``baxter-electric``'s own grippers' fingers open with the planner's jaws, and its TCP lies
between their pads; ``baxter`` carries dualasm's gripper on its flanges instead."""

import re

import numpy as np
import pytest

from dualasm import DualasmError
from dualasm.collision._geometry import link_shapes
from dualasm.robot import Robot


@pytest.fixture(scope="module")
def baxter() -> Robot:
    return Robot.load("baxter-electric")


def test_the_urdf_is_the_installed_package_file(baxter):
    assert baxter.config.urdf.is_file()
    assert baxter.config.urdf.as_posix().endswith(
        "example-robot-data/robots/baxter_description/urdf/baxter.urdf"
    )
    assert all(len(baxter.arm_columns[s]) == 7 for s in ("left", "right"))


def test_a_missing_package_names_itself_and_how_to_install(tmp_path):
    text = (Robot.load("baxter-electric").config.source).read_text()
    text = text.replace("python-package://example-robot-data/", "python-package://no-such-robot-data/")
    path = tmp_path / "mine.toml"
    path.write_text(text)
    with pytest.raises(
        DualasmError,
        match=r"mine.toml: urdf: .*'no-such-robot-data' installed \(pip install no-such-robot-data\)$",
    ):
        Robot.load(path)
    path.write_text(
        text.replace("no-such-robot-data/robots/baxter_description", "example-robot-data/robots/nowhere")
    )
    with pytest.raises(DualasmError, match=re.escape("a file ending in 'robots/nowhere/urdf/baxter.urdf'")):
        Robot.load(path)


def pad_centres(robot: Robot, side: str, width: float) -> np.ndarray:
    """The two finger pads' centres in the hand (flange) frame at jaw opening ``width``."""
    Ts = robot.fk(robot.home[None], {side: width})[0]
    flange = np.linalg.inv(Ts[robot.flange_index[side]])
    prefix = side[0] + "_gripper_"
    pads = [s for s in link_shapes(robot.config) if s.link.startswith(prefix) and s.link.endswith("_tip")]
    assert len(pads) == 2
    return np.array([(flange @ Ts[robot.links.index(s.link)] @ s.T_link_shape)[:3, 3] for s in pads])


@pytest.mark.parametrize("side", ["left", "right"])
def test_the_fingers_open_to_the_jaw_width_and_the_tcp_lies_between_them(baxter, side):
    gripper = baxter.arm(side).gripper
    pad_thickness = 0.0065
    for width in (gripper.closed_width, 0.03, gripper.stroke):
        a, b = pad_centres(baxter, side, width)
        assert abs(abs(a[1] - b[1]) - pad_thickness - width) < 1e-4, width  # the gap between the pads' faces
        tcp = baxter.arm(side).T_flange_tcp[:3, 3]
        assert np.linalg.norm((a + b) / 2 - tcp) < 0.003
    closed = pad_centres(baxter, side, gripper.closed_width)
    assert np.allclose(pad_centres(baxter, side, 0.0), closed)  # no narrower than closed
    approach = baxter.arm(side).T_flange_tcp[:3, 0]
    assert np.allclose(approach, [0, 0, 1])  # the TCP's x, the approach, is the hand's z


@pytest.mark.parametrize("name", ["baxter", "baxter-electric", "panda-pair"])
def test_without_the_package_a_builtin_robot_names_its_extra(monkeypatch, name):
    from importlib import metadata

    real = metadata.distribution

    def distribution(package):
        if package == "example-robot-data":
            raise metadata.PackageNotFoundError(package)
        return real(package)

    monkeypatch.setattr("dualasm.robot._config.metadata.distribution", distribution)
    expected = 'for the built-in robots: pip install "dualasm[robots]")'
    with pytest.raises(DualasmError, match=re.escape(expected)):
        Robot.load(name)
