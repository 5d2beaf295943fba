"""A gripper mounted by the robot config (``baxter``: dualasm's gripper on Baxter's flanges): its
boxes are where the planner's hand checks put them at every jaw width, the links it replaces
lose their geometry, the URDF file is not touched, and bad mounts are errors naming the key."""

import hashlib

import numpy as np
import pytest

from dualasm import DualasmError
from dualasm.collision import link_shapes
from dualasm.collision._hand import gripper_boxes
from dualasm.collision._model import model_file_name
from dualasm.robot import ARMS, Robot


@pytest.fixture(scope="module")
def baxter() -> Robot:
    return Robot.load("baxter")


@pytest.mark.parametrize("side", ARMS)
def test_the_mounted_boxes_are_the_hand_checks_boxes_at_every_width(baxter, side):
    gripper = baxter.arm(side).gripper
    assert gripper.mounted and gripper.joints
    prefix = f"dualasm_{side}_"
    shapes = {s.link: s for s in link_shapes(baxter.config) if s.link.startswith(prefix)}
    assert sorted(shapes) == [f"{prefix}finger1", f"{prefix}finger2", f"{prefix}palm"]
    for width in (0.0, 0.025, gripper.stroke):
        Ts = baxter.fk(baxter.home[None], {side: width})[0]
        T_world_tcp = Ts[baxter.flange_index[side]] @ baxter.arm(side).T_flange_tcp
        expected = gripper_boxes(gripper, np.array([width]), open_margin=0.0)[0]  # palm, +y, -y
        for k, name in enumerate(("palm", "finger1", "finger2")):
            s = shapes[prefix + name]
            T = np.linalg.inv(T_world_tcp) @ Ts[baxter.links.index(s.link)] @ s.T_link_shape
            assert np.allclose(T[:3, :3], np.eye(3), atol=1e-9), name  # boxes are TCP-aligned
            assert np.allclose(T[:3, 3], expected[k, 0], atol=1e-9), (name, width)
            assert np.allclose(np.array(s.size) / 2, expected[k, 1]), name


def test_the_config_opens_a_mounted_gripper_where_no_width_is_given(baxter):
    for side in ARMS:
        gripper = baxter.arm(side).gripper
        j = baxter.tree.joint_index(gripper.joints[0])
        assert baxter.full_default[j] == pytest.approx(gripper.stroke / 2)


def test_the_replaced_links_keep_their_joints_and_lose_their_geometry(baxter):
    electric = Robot.load("baxter-electric")
    replaced = set(baxter.arm("left").gripper.replaces) | set(baxter.arm("right").gripper.replaces)
    assert len(replaced) == 10
    had = {s.link for s in link_shapes(electric.config)}
    has = {s.link for s in link_shapes(baxter.config)}
    assert replaced <= had and not replaced & has
    assert had - replaced == has - {s for s in has if s.startswith("dualasm_")}
    assert set(electric.tree.joints) < set(baxter.tree.joints)
    assert baxter.config.urdf == electric.config.urdf  # the same file, read as it is


def test_mounting_does_not_touch_the_urdf_file(baxter):
    digest = hashlib.sha256(baxter.config.urdf.read_bytes()).hexdigest()
    Robot.from_config(baxter.config)
    link_shapes(baxter.config)
    assert hashlib.sha256(baxter.config.urdf.read_bytes()).hexdigest() == digest
    assert "dualasm_" not in baxter.config.urdf.read_text()


def test_the_sphere_model_is_keyed_by_the_mount(baxter, tmp_path):
    text = baxter.config.source.read_text()
    other = tmp_path / "baxter.toml"
    other.write_text(text.replace("stroke = 0.085", "stroke = 0.08"))
    changed = Robot.load(other)
    assert changed.arm("left").gripper.stroke == 0.08
    assert model_file_name(changed) != model_file_name(baxter)
    other.write_text(text)
    assert model_file_name(Robot.load(other)) == model_file_name(baxter)


@pytest.mark.parametrize(
    ("edit", "replacement", "message"),
    [
        (
            'replaces = ["left_gripper_base_link",',
            'replaces = ["no_such_link",',
            r"arms\.left\.gripper\.replaces: no link 'no_such_link'",
        ),
        (
            'replaces = ["left_gripper_base_link",',
            'replaces = ["left_lower_forearm",',
            r"link 'left_lower_forearm' is not below the flange 'left_hand_link'",
        ),
        ("mounted = true", "mounted = false", r"arms\.left\.gripper\.replaces: .*unless mounted = true"),
        (
            "mounted = true",
            'mounted = true\njoints = ["l_gripper_l_finger_joint"]',
            r"arms\.left\.gripper\.joints: .*a mounted gripper's jaws are dualasm's own",
        ),
    ],
    ids=["unknown link", "arm link", "not mounted", "jaw joints"],
)
def test_a_bad_mount_names_its_key(baxter, tmp_path, edit, replacement, message):
    text = baxter.config.source.read_text()
    assert edit in text
    path = tmp_path / "bad.toml"
    path.write_text(text.replace(edit, replacement, 1))
    with pytest.raises(DualasmError, match=message):
        Robot.load(path)


def test_the_fast_checker_calls_nothing_free_that_coal_finds_in_contact(baxter, rng):
    """Baxter with its mounted grippers in the rings-baxter scene, the base in the left hand:
    fast free implies exact free, on 1,000 configurations near home and across the limits."""
    from dualasm.collision import Attachment, ExactChecker, FastChecker, Obstacle, SphereModel
    from dualasm.geometry import make_pose
    from dualasm.task import load_task

    task = load_task("rings-baxter")
    model = SphereModel.for_robot(baxter)
    h = baxter.config.table.height
    obstacles = [Obstacle.table(baxter.config.table)]
    obstacles += [Obstacle.part(p.part, task.T_world_start(p.name, h)) for p in task.parts[1:]]
    base = task.parts[0].part
    attached = [
        Attachment("left", base, make_pose(np.eye(3), [0.03, 0.0, 0.0] - base.mesh.bounds.mean(axis=0)))
    ]
    near = baxter.home + rng.normal(0.0, 0.5, (500, baxter.dof))
    q = np.clip(np.vstack([near, baxter.sample(500, rng)]), baxter.lower, baxter.upper)
    fast = FastChecker(baxter, model, obstacles, attached).collision_free(q)
    exact = ExactChecker(baxter, model, obstacles, attached).collision_free(q)
    assert not np.any(fast & ~exact), f"{np.sum(fast & ~exact)} false negatives"
    assert exact.any() and (~exact).any()
    assert np.sum(~fast & exact) / exact.sum() < 0.5


def test_every_link_of_the_mounted_robot_is_where_pinocchio_puts_it(baxter, rng):
    """pinocchio reads the URDF as dualasm mounts it (written out as XML): every link's pose,
    the mounted fingers (one mimicking the other) at random jaw widths included."""
    from dualasm.bench._fk import pinocchio_fk

    q = baxter.sample(200, rng)
    widths = {side: rng.uniform(0.0, baxter.arm(side).gripper.stroke, 200) for side in ARMS}
    ours = baxter.fk(q, widths)
    assert np.abs(ours - pinocchio_fk(baxter)(q, widths)).max() < 1e-9
    finger = baxter.links.index("dualasm_left_finger2")
    assert np.ptp(ours[:, finger, :3, 3] - ours[:, baxter.flange_index["left"], :3, 3]) > 0.01  # they move


@pytest.mark.parametrize("name", ["baxter", "baxter-electric"])
def test_bench_ik_compares_with_pinocchio_on_baxter(name, capsys):
    """pinocchio has the fingers' mimic joints as joints of their own: they are locked with the
    rest, so its reduced model is the arm's 7 joints."""
    from dualasm.bench._ik import _pinocchio_arm
    from dualasm.cli import main

    robot = Robot.load(name)
    _, reduced, _ = _pinocchio_arm(robot, "left")
    assert reduced.nq == 7
    assert (
        main(["bench", "ik", "--robot", name, "--targets", "40", "--reference-targets", "10", "--runs", "1"])
        == 0
    )
    out = capsys.readouterr().out
    assert out.count("ratio") == 2 and "success 100.0%" in out  # both arms
