import numpy as np
import pytest
import trimesh

from dualasm.collision import ExactChecker, FastChecker, Obstacle, SphereModel, interpolate, link_shapes
from dualasm.geometry import transform_points
from dualasm.parts import cover_cylinder, cover_with_spheres
from dualasm.robot import Robot
from dualasm.task import builtin_tasks


def _inside_some_sphere(points, centres, radii):
    return np.any(np.linalg.norm(points[:, None] - centres[None], axis=-1) <= radii[None], axis=1)


@pytest.mark.parametrize(
    "mesh",
    [
        trimesh.creation.box((0.2, 0.16, 0.3)),
        trimesh.creation.box((0.06, 0.01, 0.02)),
        trimesh.creation.icosphere(2, 0.03),
    ],
    ids=["chest", "finger", "ball"],
)
def test_spheres_contain_the_solid(mesh):
    centres, radii = cover_with_spheres(mesh)
    pts = np.vstack(
        [trimesh.sample.volume_mesh(mesh, 5000), trimesh.sample.sample_surface(mesh, 5000, seed=3)[0]]
    )
    assert _inside_some_sphere(pts, centres, radii).all()


def test_axis_spheres_contain_a_cylinder():
    mesh = trimesh.creation.cylinder(0.045, 0.22, sections=64)
    centres, radii = cover_cylinder(0.045, 0.22)
    pts = np.vstack([trimesh.sample.volume_mesh(mesh, 5000), mesh.vertices])
    assert _inside_some_sphere(pts, centres, radii).all()
    assert radii.max() < 0.045 * 1.2  # and stay tight


def test_every_link_shape_is_covered(nextage, model):
    for shape in link_shapes(nextage.config):
        mine = model.link == nextage.tree.link_index(shape.link)
        # a cylinder's own surface (the shape mesh is the polygon around it)
        mesh = trimesh.creation.cylinder(*shape.size, sections=64) if shape.kind == "cylinder" else shape.mesh
        pts = transform_points(shape.T_link_shape, trimesh.sample.sample_surface(mesh, 2000, seed=0)[0])
        assert _inside_some_sphere(pts, model.centre[mine], model.radius[mine]).all(), shape.link


def test_disabled_pairs_are_adjacent_or_touching_at_home(nextage, model):
    reasons = {r for _, _, r in model.disabled}
    assert reasons <= {"adjacent", "touching at home"}
    pairs = {frozenset(p[:2]) for p in model.disabled}
    assert frozenset(("LARM_JOINT0_Link", "LARM_JOINT1_Link")) in pairs
    # the two arms are always checked against each other, and the arms against the body
    assert frozenset(("LHAND_Palm", "RHAND_Palm")) not in pairs
    assert frozenset(("CHEST_JOINT0_Link", "LARM_JOINT3_Link")) not in pairs


@pytest.mark.parametrize("task_name", sorted(builtin_tasks()))
def test_fast_checker_has_no_false_negatives(
    nextage, model, task_name, rng, task_scene, random_configurations
):
    """2,000 configurations per built-in task scene (10,000 in all): fast free implies exact free."""
    obstacles, attached = task_scene(task_name, rng)
    fast = FastChecker(nextage, model, obstacles, attached)
    exact = ExactChecker(nextage, model, obstacles, attached)
    q = random_configurations(2000, rng)
    f, e = fast.collision_free(q), exact.collision_free(q)
    assert not np.any(f & ~e), f"{np.sum(f & ~e)} false negatives"
    assert e.any() and (~e).any()  # the scene exercises both outcomes
    false_positive_rate = np.sum(~f & e) / e.sum()
    assert false_positive_rate < 0.5
    print(f"{task_name}: exact free {e.mean():.1%}, false positives {false_positive_rate:.1%} of free")  # noqa: T201


def test_margin_only_adds_caution(nextage, model, rng, task_scene, random_configurations):
    obstacles, attached = task_scene("rings", rng)
    q = random_configurations(500, rng)
    plain = FastChecker(nextage, model, obstacles, attached).collision_free(q)
    wide = FastChecker(nextage, model, obstacles, attached, margin=0.02).collision_free(q)
    assert not np.any(wide & ~plain)
    assert np.sum(plain & ~wide) > 0


def test_home_is_free_and_a_crossed_arm_is_not(nextage, model):
    fast = FastChecker(nextage, model, [Obstacle.table(nextage.config.table)])
    assert fast.valid(nextage.home).all()
    q = nextage.home.copy()
    q[nextage.joint_names.index("LARM_JOINT0")] = -1.5  # swing the left arm into the right one
    q[nextage.joint_names.index("RARM_JOINT0")] = 1.5
    exact = ExactChecker(nextage, model, [Obstacle.table(nextage.config.table)])
    assert not exact.collision_free(q[None])[0]
    assert not fast.valid(q)[0]


def test_edges_are_checked_at_the_resolution(nextage, model):
    states = interpolate(np.zeros(3), np.array([0.1, -0.05, 0.0]), 0.02)
    assert np.allclose(states[0], 0) and np.allclose(states[-1], [0.1, -0.05, 0.0])
    assert np.abs(np.diff(states, axis=0)).max() <= 0.02 + 1e-12
    fast = FastChecker(nextage, model, [Obstacle.table(nextage.config.table)])
    q = nextage.home.copy()
    bad = q.copy()
    bad[nextage.joint_names.index("LARM_JOINT0")] = -1.5
    bad[nextage.joint_names.index("RARM_JOINT0")] = 1.5
    # both ends free, the middle of a sweep through the other arm is not
    assert fast.valid(q)[0]
    assert not fast.edge_valid(q, bad)
    assert not fast.valid(np.where(np.arange(nextage.dof) == 1, 9.0, q))[0]  # out of limits


def test_cache_round_trip(nextage, model, tmp_path, monkeypatch):
    from dualasm.collision import _model

    monkeypatch.setenv("DUALASM_CACHE", str(tmp_path))
    monkeypatch.setattr(_model, "SHIPPED", tmp_path / "none shipped")  # as for a robot of one's own
    built = SphereModel.for_robot(nextage)
    again = SphereModel.for_robot(nextage)
    assert len(list(tmp_path.glob("spheres-*.npz"))) == 1
    assert np.array_equal(built.radius, again.radius) and built.disabled == again.disabled
    # the shipped model is this fit: the same spheres, each radius within one growth step (the
    # sampling spacing, at most 5 mm) of it, since trimesh's seeded surface samples (which grow
    # a sphere that misses one) differ between its releases
    assert np.array_equal(built.centre, model.centre) and np.array_equal(built.link, model.link)
    assert built.disabled == model.disabled
    assert np.abs(built.radius - model.radius).max() <= 0.005 + 1e-9


def test_a_checker_given_a_new_scene_checks_as_one_built_for_it(
    nextage, model, rng, task_scene, random_configurations
):
    obstacles, attached = task_scene("blocks", rng)
    q = random_configurations(1000, rng)
    built = FastChecker(nextage, model, obstacles, attached, opening={"left": 0.03})
    reused = FastChecker(nextage, model).with_scene(obstacles, attached, opening={"left": 0.03})
    free = built.collision_free(q)
    assert np.array_equal(reused.collision_free(q), free)
    assert free.any() and (~free).any()
    # and back to the empty scene: the carried parts and the table are gone again
    bare = reused.with_scene([], [])
    assert bare.collision_free(q).sum() > free.sum()


@pytest.mark.parametrize("side", ["left", "right"])
def test_a_checker_without_an_arm_refuses_only_what_the_whole_one_does_whatever_that_arm(
    nextage, model, rng, task_scene, random_configurations, side
):
    obstacles, attached = task_scene("blocks", rng)  # the base in the left hand, a block in the right
    whole = FastChecker(nextage, model, obstacles, attached)
    half = whole.without_arm(side)
    q = random_configurations(1000, rng)
    free, half_free = whole.collision_free(q), half.collision_free(q)
    assert not np.any(free & ~half_free)  # its tests are some of the whole checker's
    assert np.any(half_free & ~free) and np.any(~half_free)  # some left out, some kept
    moved = q.copy()  # the left-out arm anywhere else: the same answers
    cols = nextage.arm_columns[side]
    moved[:, cols] = random_configurations(1000, rng)[:, cols]
    assert np.array_equal(half.collision_free(moved), half_free)
    # a new scene keeps the arm left out
    bare = half.with_scene(obstacles=[Obstacle.table(nextage.config.table)])
    assert np.array_equal(bare.collision_free(moved), bare.collision_free(q))


def test_a_box_piece_is_the_box_trimesh_makes_with_the_same_planes():
    import trimesh

    from dualasm.collision import box_piece
    from dualasm.collision._world import halfspaces
    from dualasm.geometry import make_pose, rpy_to_matrix

    rng = np.random.default_rng(4)
    for _ in range(5):
        half = rng.uniform(0.005, 0.05, 3)
        T = make_pose(rpy_to_matrix(rng.uniform(-np.pi, np.pi, 3)), rng.uniform(-0.3, 0.3, 3))
        ours, theirs = box_piece(half, T), trimesh.creation.box(2 * half, T)
        assert np.allclose(np.sort(ours.vertices, axis=0), np.sort(theirs.vertices, axis=0))
        assert np.isclose(ours.volume, theirs.volume) and ours.is_watertight
        fresh = trimesh.Trimesh(ours.vertices, ours.faces)  # planes found from the faces again
        assert np.allclose(np.sort(halfspaces(ours), axis=0), np.sort(halfspaces(fresh), axis=0), atol=1e-9)


def test_the_built_in_robot_ships_its_current_sphere_model(nextage, monkeypatch, tmp_path):
    from dualasm.collision._model import SHIPPED, model_file_name

    # the file for this URDF, config and fitting version: stale after any change to them
    assert (SHIPPED / model_file_name(nextage)).is_file()
    monkeypatch.setenv("DUALASM_CACHE", str(tmp_path))  # an empty cache, as on a fresh install
    shipped = SphereModel.for_robot(nextage)
    fitted = SphereModel.for_robot(nextage, use_cache=False)
    assert np.array_equal(shipped.link, fitted.link)
    assert np.array_equal(shipped.centre, fitted.centre)
    # each radius within one growth step (the sampling spacing, at most 5 mm) of the fit: trimesh's
    # seeded surface samples, which grow a sphere that misses one, differ between its releases
    assert np.abs(shipped.radius - fitted.radius).max() <= 0.005 + 1e-9
    assert shipped.disabled == fitted.disabled
    assert not list(tmp_path.iterdir())  # nothing fitted nor written


def test_baxter_ships_its_sphere_model(monkeypatch, tmp_path):
    """Baxter's model takes about 45 s to fit: a fresh install reads the shipped one (stale,
    and this fails, when example-robot-data's URDF or the config's mounts change)."""
    from dualasm.collision._model import SHIPPED, model_file_name

    baxter = Robot.load("baxter")
    assert (SHIPPED / model_file_name(baxter)).is_file()
    monkeypatch.setenv("DUALASM_CACHE", str(tmp_path))
    model = SphereModel.for_robot(baxter)
    assert {baxter.links[i] for i in model.link} >= {"dualasm_left_palm", "dualasm_right_finger2"}
    assert not list(tmp_path.iterdir())


def test_packed_pieces_know_each_piece_s_box_centre_and_reach(rng):
    from dualasm.collision._hand import ConvexSet

    pieces = [
        trimesh.convex.convex_hull(rng.normal(size=(int(rng.integers(8, 40)), 3)) * rng.uniform(0.01, 0.1))
        for _ in range(7)
    ]
    packed = ConvexSet(pieces)
    for k, p in enumerate(pieces):
        assert np.allclose(packed.centre[k], p.bounds.mean(axis=0), atol=1e-15)
        assert np.isclose(packed.radius[k], np.linalg.norm(p.vertices - packed.centre[k], axis=1).max())
    assert len(ConvexSet([])) == 0


def test_checkers_that_share_load_tables_answer_as_fresh_ones(
    nextage, model, rng, task_scene, random_configurations
):
    """The sphere, piece and pair tables of carried parts are kept per set of parts and hands:
    a checker switched to other loads, or back, answers as one built from scratch."""
    from dualasm.collision import _fast

    obstacles, attached = task_scene("rings", rng)
    _, other = task_scene("blocks", rng)
    q = random_configurations(400, rng)
    first = FastChecker(nextage, model, obstacles, attached)
    answers = {}
    for name, loads in (
        ("rings", attached),
        ("blocks", other),
        ("rings again", attached),
        ("one", attached[:1]),
    ):
        switched = first.with_scene(attached=loads).collision_free(q)
        _fast._LOAD_TABLES.clear()
        fresh = FastChecker(nextage, model, obstacles, loads).collision_free(q)
        assert np.array_equal(switched, fresh), name
        answers[name] = fresh
    assert np.array_equal(answers["rings"], answers["rings again"])
    assert not np.array_equal(answers["rings"], answers["blocks"])  # other loads: other answers
