"""``panda-pair``: a robot config composed of two single-arm URDFs (example-robot-data's Panda,
unedited) at their base poses, with their own hands. The composed URDF keeps every element of
its sources (mimic joints too) under prefixed names, other tools read it, and each arm moves as
the single Panda does."""

import re
from pathlib import Path

import numpy as np
import pytest

from dualasm import DualasmError
from dualasm.collision import ExactChecker, FastChecker, SphereModel
from dualasm.collision._model import LinkPieces
from dualasm.geometry import pose_from_xyz_rpy
from dualasm.robot import KinematicTree, Robot

ARM = "python-package://example-robot-data/robots/panda_description/urdf/panda.urdf"


@pytest.fixture(scope="module")
def pair() -> Robot:
    return Robot.load("panda-pair")


def _single(pair: Robot) -> KinematicTree:
    from dualasm.robot._compose import mesh_sources

    (left, right) = mesh_sources(pair.config.urdf)
    assert left == right and left.name == "panda.urdf"
    return KinematicTree.from_urdf(left)


@pytest.mark.parametrize(("side", "y"), [("left", 0.35), ("right", -0.35)])
def test_each_arm_moves_as_the_single_panda_at_its_base(pair, rng, side, y):
    single = _single(pair)
    q = pair.sample(50, rng)
    arm = q[:, pair.arm_columns[side]]
    full = np.zeros((len(q), len(single.joints)))
    full[:, [single.joints.index(f"panda_joint{k}") for k in range(1, 8)]] = arm
    hand = single.fk(full)[:, single.links.index("panda_hand")]
    base = pose_from_xyz_rpy([0.0, y, 0.0], [0.0, 0.0, 0.0])
    ours = pair.fk(q)[:, pair.tree.link_index(f"{side}_panda_hand")]
    assert np.allclose(ours, base @ hand, atol=1e-12)
    # the other arm's joints do not move this arm
    other = "right" if side == "left" else "left"
    moved = q.copy()
    moved[:, pair.arm_columns[other]] = pair.sample(len(q), rng)[:, pair.arm_columns[other]]
    assert np.allclose(pair.fk(moved)[:, pair.tree.link_index(f"{side}_panda_hand")], ours)


def test_pinocchio_reads_the_composed_file_and_agrees(pair, rng):
    pin = pytest.importorskip("pinocchio")
    model = pin.buildModelFromUrdf(str(pair.config.urdf))
    data = model.createData()
    assert model.nq == 18  # 7 + 2 fingers per arm (pinocchio keeps mimic joints as joints)
    for q in pair.sample(10, rng):
        full = pair.full_q(q[None])[0]
        qp = pin.neutral(model)
        for name, value in zip(pair.tree.joints, full, strict=True):
            qp[model.joints[model.getJointId(name)].idx_q] = value
        for mimic in ("left", "right"):  # the second finger follows the first
            qp[model.joints[model.getJointId(f"{mimic}_panda_finger_joint2")].idx_q] = full[
                pair.tree.joints.index(f"{mimic}_panda_finger_joint1")
            ]
        pin.framesForwardKinematics(model, data, qp)
        ours = pair.fk(q[None])[0]
        for link in ("left_panda_hand", "right_panda_leftfinger", "right_panda_rightfinger"):
            theirs = data.oMf[model.getFrameId(link)].homogeneous
            assert np.allclose(ours[pair.tree.link_index(link)], theirs, atol=1e-9), link


@pytest.mark.parametrize("side", ["left", "right"])
def test_the_mimic_finger_opens_with_the_jaws(pair, side):
    text = Path(pair.config.urdf).read_text()
    assert re.search(rf'<mimic joint="{side}_panda_finger_joint1"', text)
    for width in (0.0, 0.03, 0.08):
        Ts = pair.fk(pair.home[None], {side: width})[0]
        a, b = (Ts[pair.tree.link_index(f"{side}_panda_{f}finger")][:3, 3] for f in ("left", "right"))
        assert np.isclose(np.linalg.norm(a - b), width, atol=1e-12)


def test_the_tcp_lies_between_the_finger_pads(pair):
    T = pair.tcp(pair.home[None], "left")[0]
    tcp_link = pair.fk(pair.home[None])[0][pair.tree.link_index("left_panda_hand_tcp")]
    assert np.allclose(T[:3, 3], tcp_link[:3, 3], atol=1e-12)  # the URDF's own TCP frame
    assert np.allclose(T[:3, 0], tcp_link[:3, 2], atol=1e-12)  # x: the approach, the hand's z
    assert np.allclose(T[:3, 1], tcp_link[:3, 1], atol=1e-12)  # y: the fingers' axis


def test_config_errors_name_the_key(tmp_path):
    text = Path(Robot.load("panda-pair").config.source).read_text()
    base = "base = { xyz = [0.0, -0.35, 0.0], rpy_deg = [0, 0, 0] }\n"
    cases = [
        (text.replace('name = "panda-pair"', f'name = "panda-pair"\nurdf = "{ARM}"'), r"urdf: .*beside"),
        (text.replace('prefix = "right_"', 'prefix = "left_"'), r"a different prefix for each arm"),
        (text.replace(base, ""), r"compose.right.base: missing"),
        (text.replace("panda_description/urdf", "nowhere", 1), r"compose.left.urdf: .*a file ending"),
    ]
    for k, (mine, message) in enumerate(cases):
        assert mine != text, k
        path = tmp_path / f"mine{k}.toml"
        path.write_text(mine)
        with pytest.raises(DualasmError, match=message):
            Robot.load(path)


def test_the_panda_s_hull_meshes_are_pieces_and_the_fast_check_stays_exact(pair, rng):
    """The Panda's collision meshes are their convex hulls (trimesh's strict test says concave):
    they are kept as pieces, which decide where the spheres touch. Without them the spheres of
    the hand and link5 called half the reachable poses in collision."""
    pieces = LinkPieces.from_shapes(pair)
    for side in ("left", "right"):
        for k in (*range(8), "hand"):
            link = f"{side}_panda_link{k}" if k != "hand" else f"{side}_panda_hand"
            assert pieces.volume[pair.tree.link_index(link)] > 0, link
    model = SphereModel.for_robot(pair)
    q = pair.sample(1500, rng)
    fast, exact = FastChecker(pair, model).collision_free(q), ExactChecker(pair, model).collision_free(q)
    assert not np.any(fast & ~exact), f"{np.sum(fast & ~exact)} false negatives"
    assert exact.any() and (~exact).any()
    assert np.sum(~fast & exact) / exact.sum() < 0.05


def test_panda_pair_ships_its_sphere_model(pair, monkeypatch, tmp_path):
    """The composed URDF's bytes do not depend on where things are installed: its file name, and
    the shipped model's, are the same on every machine."""
    from dualasm.collision._model import SHIPPED, model_file_name

    assert (SHIPPED / model_file_name(pair)).is_file()
    monkeypatch.setenv("DUALASM_CACHE", str(tmp_path))
    again = Robot.load("panda-pair")
    assert again.config.urdf.read_bytes() == pair.config.urdf.read_bytes()
    assert str(tmp_path) in str(again.config.urdf)
    SphereModel.for_robot(again)
    assert not (set(p.name for p in tmp_path.iterdir()) - {"robots"})  # the URDF only, nothing fitted
