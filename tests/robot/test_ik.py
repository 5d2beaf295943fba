from importlib import metadata
from pathlib import Path

import numpy as np
import pytest

from dualasm import DualasmError
from dualasm.robot import ARMS, IkConfig, Robot, solve_ik


@pytest.fixture(scope="module")
def baxter(tmp_path_factory) -> Robot:
    """The 7-DoF Baxter URDF of the example-robot-data package, loaded without edits."""
    urdf = metadata.distribution("example-robot-data").locate_file(
        "cmeel.prefix/share/example-robot-data/robots/baxter_description/urdf/baxter.urdf"
    )
    text = (Path(__file__).parent / "baxter.toml").read_text().replace('urdf = "URDF"', f'urdf = "{urdf}"')
    path = tmp_path_factory.mktemp("baxter") / "baxter.toml"
    path.write_text(text)
    return Robot.load(path)


def _reachable_targets(robot, side, n, rng):
    q = np.tile(robot.home, (n, 1))
    cols = robot.arm_columns[side]
    q[:, cols] = rng.uniform(robot.lower[cols], robot.upper[cols], (n, len(cols)))
    return q, robot.tcp(q, side)


def _check(robot, side, res, T, config):
    # every success re-checked by forward kinematics, within limits, other joints untouched
    reached = robot.tcp(res.q[res.success], side)
    assert np.linalg.norm(reached[:, :3, 3] - T[res.success, :3, 3], axis=1).max() <= config.pos_tol
    dR = np.einsum("nji,njk->nik", reached[:, :3, :3], T[res.success, :3, :3])
    angle = np.arccos(np.clip((np.trace(dR, axis1=1, axis2=2) - 1) / 2, -1, 1))
    assert angle.max() <= config.rot_tol
    assert np.all(res.q >= robot.lower - 1e-12) and np.all(res.q <= robot.upper + 1e-12)
    others = np.setdiff1d(np.arange(robot.dof), robot.arm_columns[side])
    assert np.allclose(res.q[:, others], robot.home[others])


@pytest.mark.parametrize("side", ARMS)
def test_ik_solves_reachable_targets_nextage(nextage, rng, side):
    _, T = _reachable_targets(nextage, side, 1000, rng)
    config = IkConfig()
    res = solve_ik(nextage, side, T, rng=rng, config=config)
    assert res.rate >= 0.995
    _check(nextage, side, res, T, config)


@pytest.mark.parametrize("side", ARMS)
def test_ik_solves_reachable_targets_7dof(baxter, rng, side):
    assert len(baxter.arm_columns[side]) == 7
    _, T = _reachable_targets(baxter, side, 1000, rng)
    res = solve_ik(baxter, side, T, rng=rng)
    assert res.rate >= 0.995
    _check(baxter, side, res, T, IkConfig())


@pytest.mark.parametrize("robot_name", ["nextage", "baxter"])
def test_seeded_ik_stays_near_the_seed(robot_name, nextage, baxter, rng):
    robot = {"nextage": nextage, "baxter": baxter}[robot_name]
    q, T = _reachable_targets(robot, "left", 300, rng)
    cols = robot.arm_columns["left"]
    seed = q.copy()
    seed[:, cols] += rng.normal(0.0, 0.02, (300, len(cols)))
    seed = np.clip(seed, robot.lower, robot.upper)
    res = solve_ik(robot, "left", T, rng=rng, seed=seed)
    assert res.rate == 1.0
    jump = np.abs(res.q - seed).max(axis=1)
    assert np.percentile(jump, 99) < 0.15  # continuity: no joint jumps from a nearby seed
    assert np.mean(res.attempts == 1) > 0.99


def test_unreachable_targets_fail_cleanly(nextage, rng):
    T = np.tile(np.eye(4), (5, 1, 1))
    T[:, 0, 3] = 2.0  # two metres in front: out of reach
    res = solve_ik(nextage, "right", T, rng=rng, config=IkConfig(restarts=3))
    assert not res.success.any() and np.all(res.pos_err > 1.0)


def test_same_seed_same_solutions(nextage):
    _, T = _reachable_targets(nextage, "right", 50, np.random.default_rng(1))
    a = solve_ik(nextage, "right", T, rng=np.random.default_rng(7))
    b = solve_ik(nextage, "right", T, rng=np.random.default_rng(7))
    assert np.array_equal(a.q, b.q)


def test_limit_margin_is_respected(nextage, rng):
    _, T = _reachable_targets(nextage, "left", 200, rng)
    config = IkConfig(limit_margin=0.05)
    res = solve_ik(nextage, "left", T, rng=rng, config=config)
    cols = nextage.arm_columns["left"]
    assert np.all(res.q[:, cols] >= nextage.lower[cols] + 0.05 - 1e-12)
    assert np.all(res.q[:, cols] <= nextage.upper[cols] - 0.05 + 1e-12)
    with pytest.raises(DualasmError, match="limit_margin"):
        solve_ik(nextage, "left", T, rng=rng, config=IkConfig(limit_margin=10.0))


def test_targets_and_seeds_of_the_wrong_shape_are_refused(nextage, rng):
    _, T = _reachable_targets(nextage, "left", 12, rng)
    assert solve_ik(nextage, "left", T[0], rng=rng).success.shape == (1,)  # one pose is a batch of one
    with pytest.raises(DualasmError, match=r"expected \(4, 4\) or \(n, 4, 4\)"):
        solve_ik(nextage, "left", T.reshape(4, 3, 4, 4), rng=rng)  # not silently flattened
    with pytest.raises(DualasmError, match="seed of shape"):
        solve_ik(nextage, "left", T, rng=rng, seed=nextage.home[:3])


@pytest.mark.parametrize(
    ("field", "value"),
    [("pos_tol", 0.0), ("rot_tol", float("nan")), ("restarts", -1), ("max_step", float("inf"))],
)
def test_ik_config_refuses_bad_values(field, value):
    from dualasm.config import ConfigError

    with pytest.raises(ConfigError, match=field):
        IkConfig(**{field: value})


def test_the_ik_kernel_is_compiled_for_one_layout(nextage):
    """Seeds given once, per target, or as a slice all reach the kernel C-ordered: one compilation
    (a second one costs about 6 s on a first run)."""
    from dualasm.robot import _ik

    T = nextage.tcp(np.tile(nextage.home, (3, 1)), "left")
    rng = np.random.default_rng(0)
    solve_ik(nextage, "left", T, rng=rng)
    solve_ik(nextage, "left", T, rng=rng, seed=np.tile(nextage.home, (3, 1)))
    solve_ik(nextage, "left", T, rng=rng, seed=np.asfortranarray(np.tile(nextage.home, (3, 1))))
    layouts = {str(sig[1]) for sig in _ik._ik_kernel.signatures}
    assert layouts == {"array(float64, 2d, C)"}, layouts


@pytest.mark.parametrize("robot_name", ["nextage", "baxter"])
def test_a_stalled_attempt_gives_way_to_the_next_restart(robot_name, nextage, baxter):
    """With ``stall`` an attempt whose error has not halved in that many iterations ends early:
    screening's setting (6 restarts, stall 8) solves reachable targets at least about as often
    as 4 restarts run to the end; checking at every iteration (stall 1) gives up on attempts
    that would converge."""
    robot = {"nextage": nextage, "baxter": baxter}[robot_name]
    _, T = _reachable_targets(robot, "left", 1000, np.random.default_rng(3))
    rate = {}
    for restarts, stall in ((4, 0), (6, 8), (4, 8), (4, 1)):
        config = IkConfig(restarts=restarts, stall=stall)
        res = solve_ik(robot, "left", T, rng=np.random.default_rng(4), config=config)
        _check(robot, "left", res, T, config)
        rate[restarts, stall] = res.rate
    assert rate[6, 8] >= rate[4, 0] - 0.01, rate
    assert rate[4, 8] < rate[6, 8], rate  # the stall costs some successes, more restarts win them back
    assert rate[4, 1] < rate[4, 0] - 0.05, rate
