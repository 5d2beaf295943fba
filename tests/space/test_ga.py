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


ARCH_TASK = """\
name = "arch"
robot = "nextage"

[[parts]]
name = "arch"
mesh = "arch.stl"
start = { xyz = [0.42, 0.15, 0.0] }

[[parts]]
name = "block"
builder = "block"
params = { size = [0.02, 0.02, 0.02] }
start = { xyz = [0.30, -0.15, 0.0] }

[[steps]]
part = "block"
pose = { xyz = [-0.02, 0.0, 0.01] }
removal = [1.0, 0.0, 0.0]
insert_distance = 0.09
"""


def _arch(folder):
    """A plate with an arch over it: two pillars and a bar 30 mm up, at x = 30..50 mm."""
    import trimesh

    def box(size, centre):
        m = trimesh.creation.box(size)
        m.apply_translation(centre)
        return m

    plate = box((0.16, 0.08, 0.01), (0.0, 0.0, -0.005))
    pillars = [box((0.02, 0.01, 0.04), (0.04, y, 0.02)) for y in (-0.035, 0.035)]
    bar = box((0.02, 0.08, 0.01), (0.04, 0.0, 0.035))
    arch = trimesh.boolean.union([plate, *pillars, bar], engine="manifold")
    arch.export(folder / "arch.stl")


def test_a_grasp_whose_hand_passes_through_a_mate_on_the_way_in_is_not_free(nextage, tmp_path):
    """The block slides in under an arch: grasps clear at the seat and at the pre-insertion whose
    hand would pass through the arch in between are not free in the assembly (coal agrees)."""
    from dualasm.collision import ConvexSet, Obstacle, exact_hands_free

    _arch(tmp_path)
    (tmp_path / "arch.toml").write_text(ARCH_TASK)
    task = load_task(tmp_path / "arch.toml")
    gripper = nextage.arm("left").gripper
    ga = GASpace.build(task, gripper, use_cache=False)
    along = (0.0, 0.25, 0.5, 0.75, 1.0)
    present = ["arch", "block"]
    ends = ga.free_in_assembly("block", present, (0.0,)) & ga.free_in_assembly("block", present, (1.0,))
    swept = ga.free_in_assembly("block", present, along)
    assert swept.sum() < ends.sum() and not np.any(swept & ~ends)
    dropped = np.flatnonzero(ends & ~swept)
    g = ga.grasps["block"]
    T_in = task.steps[0].inserting(along)
    pieces = ConvexSet(list(Obstacle.part(task.part("arch").part, np.eye(4)).pieces))
    for k in dropped[:5]:
        hands = T_in @ g.T_part_tcp[k]
        assert not exact_hands_free(gripper, hands, np.full(len(hands), g.width[k]), pieces.pieces).all()
