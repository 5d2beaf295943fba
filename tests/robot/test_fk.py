import numpy as np
import pinocchio as pin
import pytest

from dualasm import DualasmError
from dualasm.robot import ARMS, KinematicTree, Robot


def _pinocchio_poses(robot: Robot, q: np.ndarray) -> np.ndarray:
    model = pin.buildModelFromUrdf(str(robot.config.urdf))
    data = model.createData()
    cols = [model.idx_qs[model.getJointId(j)] for j in robot.tree.joints]
    frames = [model.getFrameId(link) for link in robot.links]
    out = np.empty((len(q), len(frames), 4, 4))
    for k, qk in enumerate(robot.full_q(q)):
        qp = np.zeros(model.nq)
        qp[cols] = qk
        pin.forwardKinematics(model, data, qp)
        pin.updateFramePlacements(model, data)
        out[k] = [data.oMf[f].homogeneous for f in frames]
    return out


def test_fk_matches_pinocchio_on_random_configs(nextage, rng):
    q = nextage.sample(1000, rng)
    assert np.abs(nextage.fk(q) - _pinocchio_poses(nextage, q)).max() < 1e-9


def test_the_numpy_fk_the_judges_use_matches_pinocchio_and_the_kernel(nextage, rng):
    q = nextage.sample(300, rng)
    opening = {"left": rng.uniform(0.0, 0.06, 300)}  # the jaws (mimic fingers) move too
    poses = nextage.fk_numpy(q, opening)
    assert np.abs(poses - nextage.fk(q, opening)).max() < 1e-12
    assert np.abs(nextage.fk_numpy(q) - _pinocchio_poses(nextage, q)).max() < 1e-9
    with pytest.raises(DualasmError, match="expected 19"):
        nextage.tree.fk_numpy(q)


@pytest.mark.parametrize("side", ARMS)
def test_tcp_matches_pinocchio_for_each_arm(nextage, rng, side):
    q = np.tile(nextage.home, (1000, 1))
    cols = nextage.arm_columns[side]
    q[:, cols] = rng.uniform(nextage.lower[cols], nextage.upper[cols], (1000, len(cols)))
    flange = nextage.flange_index[side]
    expected = _pinocchio_poses(nextage, q)[:, flange] @ nextage.arm(side).T_flange_tcp
    assert np.abs(nextage.tcp(q, side) - expected).max() < 1e-9


def test_planned_joint_order_and_limits(nextage):
    assert nextage.joint_names[0] == "CHEST_JOINT0"
    assert nextage.joint_names[1:7] == tuple(f"LARM_JOINT{i}" for i in range(6))
    assert nextage.joint_names[7:] == tuple(f"RARM_JOINT{i}" for i in range(6))
    assert np.allclose(nextage.velocity, 0.5)
    i = nextage.joint_names.index("RARM_JOINT3")
    assert np.allclose([nextage.lower[i], nextage.upper[i]], [-2.87979, 1.8326])


def test_home_tcps_in_front_of_the_robot_mirrored(nextage):
    left = nextage.tcp(nextage.home, "left")[0, :3, 3]
    right = nextage.tcp(nextage.home, "right")[0, :3, 3]
    assert left[0] > 0.2 and left[1] > 0.1
    assert np.allclose(left * [1, -1, 1], right, atol=1e-6)
    assert left[2] > nextage.config.table.height


def test_prismatic_and_mimic_joints(tmp_path):
    urdf = tmp_path / "slider.urdf"
    urdf.write_text("""<robot name="s">
      <link name="base"/><link name="a"/><link name="b"/>
      <joint name="slide" type="prismatic"><parent link="base"/><child link="a"/>
        <origin xyz="0 0 0.1" rpy="0 0 1.5707963267948966"/><axis xyz="1 0 0"/>
        <limit lower="0" upper="1" effort="1" velocity="1"/></joint>
      <joint name="follow" type="prismatic"><parent link="a"/><child link="b"/>
        <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
        <limit lower="0" upper="1" effort="1" velocity="1"/>
        <mimic joint="slide" multiplier="2" offset="0.1"/></joint>
    </robot>""")
    tree = KinematicTree.from_urdf(urdf)
    assert tree.joints == ("slide",)
    for Ts in (tree.fk(np.array([[0.3]])), tree.fk_numpy(np.array([[0.3]]))):
        assert np.allclose(Ts[0, tree.link_index("a"), :3, 3], [0.0, 0.3, 0.1])
        assert np.allclose(Ts[0, tree.link_index("b"), :3, 3], [0.0, 0.3 + 0.7, 0.1])


def test_bad_robot_inputs(tmp_path, nextage):
    with pytest.raises(DualasmError, match="did you mean 'nextage'"):
        Robot.load("nextag")
    with pytest.raises(DualasmError, match="URDF file not found"):
        KinematicTree.from_urdf(tmp_path / "none.urdf")
    config = nextage.config.source.read_text().replace(
        'flange = "LARM_JOINT5_Link"', 'flange = "LARM_JOINT5"'
    )
    (tmp_path / "nextage.urdf").write_text(nextage.config.urdf.read_text())
    (tmp_path / "robot.toml").write_text(config)
    with pytest.raises(DualasmError, match=r"arms.left.flange.*did you mean 'LARM_JOINT5_Link'"):
        Robot.load(tmp_path / "robot.toml")
    with pytest.raises(DualasmError, match="expected 13"):
        nextage.fk(np.zeros((2, 12)))
