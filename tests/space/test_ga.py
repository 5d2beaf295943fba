import numpy as np

from dualasm.space import GASpace, SpaceConfig, positions
from dualasm.task import load_task


def test_positions_fill_the_box_deterministically():
    config = SpaceConfig(positions=9)
    p = positions(config)
    assert len(p) == 9 and np.allclose(p[0], config.center)
    assert np.all(np.abs(p - config.center) <= np.asarray(config.half_extent) + 1e-12)
    assert np.array_equal(p, positions(config))
    assert len(np.unique(p, axis=0)) == 9


def test_ga_space_is_cached(nextage, tmp_path, monkeypatch):
    monkeypatch.setenv("DUALASM_CACHE", str(tmp_path))
    task = load_task("rings")
    gripper = nextage.arm("left").gripper
    first = GASpace.build(task, gripper)
    again = GASpace.build(task, gripper)
    assert not first.from_cache and again.from_cache
    for name in first.grasps:
        assert np.array_equal(first.grasps[name].T_part_tcp, again.grasps[name].T_part_tcp)
        assert np.array_equal(first.placements[name].grasps, again.placements[name].grasps)
    assert len(list(tmp_path.glob("ga-rings-*.npz"))) == 1


def test_ga_space_free_grasps(nextage):
    task = load_task("rings")
    ga = GASpace.build(task, nextage.arm("left").gripper, use_cache=False)
    for p in task.parts:
        free = ga.free_at_start(p.name, nextage.config.table.height)
        assert 0 < free.sum() < len(free)
    # in the assembly, the base's grasps shrink as rings arrive
    alone = ga.free_in_assembly("base", ["base"])
    one = ga.free_in_assembly("base", ["base", "ring1"])
    two = ga.free_in_assembly("base", ["base", "ring1", "ring2"])
    assert alone.all() and np.all(one >= two) and one.sum() > two.sum()
    table = ga.free_of_table("base", ga.assembly.T_world_asm, nextage.config.table.height)
    assert table.shape == (len(ga.assembly), len(ga.grasps["base"]))
    assert len(ga.assembly) == SpaceConfig().positions * 42 * SpaceConfig().spins


def test_halton_points_equal_scipys():
    from scipy.stats import qmc

    from dualasm.space import halton

    for d in (1, 2, 3):
        assert np.array_equal(halton(200, d), qmc.Halton(d=d, scramble=False).random(200))
