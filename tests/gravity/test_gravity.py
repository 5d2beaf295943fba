import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from dualasm.gravity import gravity_ok, removal_angles
from dualasm.space import AssemblySpace, SpaceConfig
from dualasm.task import load_task


@settings(max_examples=50, deadline=None)
@given(st.integers(0, 2**32 - 1), st.floats(0.0, 179.0))
def test_gravity_filter_keeps_exactly_the_poses_that_pass(seed, threshold):
    rng = np.random.default_rng(seed)
    R = Rotation.random(200, random_state=seed).as_matrix()
    d = rng.normal(size=(3, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    thresholds = np.array([threshold, threshold / 2, 90.0])
    ok = gravity_ok(R, d, thresholds)
    world = np.einsum("nij,mj->nmi", R, d)
    g = np.array([0.0, 0.0, -1.0])
    angle = np.degrees(
        np.arctan2(np.linalg.norm(np.cross(world, g), axis=-1), world @ g)
    )  # independent formula
    assert np.array_equal(ok, np.all(angle > thresholds, axis=1))
    assert np.allclose(removal_angles(R, d), angle, atol=1e-6)


def test_assembly_space_size_and_step_filters():
    task = load_task("rings")
    space = AssemblySpace.for_task(task)
    config = SpaceConfig()
    assert len(space) == config.positions * 42 * config.spins
    R = space.T_world_asm[:, :3, :3]
    up = lambda d: (R @ np.asarray(d, float))[:, 2] > 0  # noqa: E731  (90 deg: pointing above the horizon)
    assert np.array_equal(space.for_step(task, 1), np.flatnonzero(up([0, 0, 1])))
    assert np.array_equal(space.for_step(task, 2), np.flatnonzero(up([0, 0, 1]) & up([1, 0, 0])))
    assert np.array_equal(space.for_step(task, 1, include_added=False), np.arange(len(space)))


def test_blocks_keep_the_plate_within_5_degrees_of_level():
    task = load_task("blocks")
    space = AssemblySpace.for_task(task)
    kept = space.for_step(task, 1)
    assert len(kept) > 0
    normal_z = space.T_world_asm[kept][:, 2, 2]
    assert np.all(normal_z > np.cos(np.radians(5.0)))
