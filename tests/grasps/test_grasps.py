import numpy as np
import pytest
import trimesh

from dualasm.collision import ConvexSet, exact_hands_free, hands_free
from dualasm.geometry import make_pose, rpy_to_matrix
from dualasm.geometry.tolerances import OPEN_MARGIN
from dualasm.grasps import GraspConfig, parallel_grasps
from dualasm.task import load_task

PARTS = [
    ("rings", "base"),
    ("rings", "ring1"),
    ("blocks", "plate"),
    ("blocks", "block1"),
    ("wheel", "axle"),
    ("wheel", "bolt"),
    ("peg", "slot"),
    ("bearing", "bearing"),
]


@pytest.fixture(scope="module")
def gripper(nextage):
    return nextage.arm("left").gripper


def _part(task, name):
    return load_task(task).part(name).part


@pytest.mark.parametrize(("task", "name"), PARTS)
def test_parallel_grasps_are_sound(task, name, gripper):
    part = _part(task, name)
    config = GraspConfig()
    g = parallel_grasps(part, gripper, config)
    assert len(g) > 0
    # contacts on the surface, with anti-parallel normals along the closing axis
    flat = g.contacts.reshape(-1, 3)
    _, distance, tri = trimesh.proximity.closest_point(part.mesh, flat)
    assert distance.max() < 1e-6
    normals = part.mesh.face_normals[tri].reshape(-1, 2, 3)
    assert np.all(
        np.einsum("ij,ij->i", normals[:, 0], normals[:, 1]) <= -np.cos(np.radians(config.normal_tol_deg))
    )
    axis = g.contacts[:, 1] - g.contacts[:, 0]
    assert np.allclose(np.linalg.norm(axis, axis=1), g.width)
    assert np.allclose(np.abs(np.einsum("ij,ij->i", axis / g.width[:, None], g.T_part_tcp[:, :3, 1])), 1.0)
    assert np.allclose(g.T_part_tcp[:, :3, 3], g.contacts.mean(axis=1))
    assert np.all(g.width <= gripper.stroke - 2 * OPEN_MARGIN) and np.all(g.width >= config.min_width)
    R = g.T_part_tcp[:, :3, :3]
    assert np.allclose(R @ np.swapaxes(R, 1, 2), np.eye(3), atol=1e-9) and np.allclose(np.linalg.det(R), 1)


def _coal_boxes_hit(gripper, T_world_tcp, width, pieces) -> np.ndarray:
    return ~exact_hands_free(gripper, T_world_tcp, width, pieces)


@pytest.mark.parametrize(("task", "name"), PARTS)
def test_no_grasp_cuts_into_its_own_part(task, name, gripper):
    part = _part(task, name)
    g = parallel_grasps(part, gripper)
    assert not _coal_boxes_hit(gripper, g.T_part_tcp, g.width, part.pieces).any()


def test_hand_check_has_no_false_negatives_near_contact(gripper, rng):
    """20,000+ grasp x pose pairs: a ring's grasps with the ring near the branched base."""
    task = load_task("rings")
    ring, base = task.part("ring1").part, task.part("base").part
    g = parallel_grasps(ring, gripper)
    n_poses = 20_000 // len(g) + 1
    poses = make_pose(
        rpy_to_matrix(rng.uniform(-np.pi, np.pi, (n_poses, 3))),
        rng.uniform([-0.08, -0.08, -0.04], [0.08, 0.08, 0.12], (n_poses, 3)),
    )
    free = hands_free(gripper, g.T_part_tcp, g.width, ConvexSet(base.pieces), T_world_frame=poses)
    T = (poses[:, None] @ g.T_part_tcp[None]).reshape(-1, 4, 4)
    width = np.tile(g.width, n_poses)
    hit = _coal_boxes_hit(gripper, T, width, base.pieces)
    assert len(T) >= 20_000
    assert hit.any() and (~hit).any()
    assert not np.any(free.ravel() & hit)
    fp = np.sum(~free.ravel() & ~hit) / np.sum(~hit)
    print(f"hand check: {len(T)} pairs, {hit.mean():.1%} colliding, false positives {fp:.2%} of free")  # noqa: T201
    assert fp < 0.1


def test_counts_reach_the_papers_and_grow_with_density(gripper):
    for task, name in [("rings", "base"), ("rings", "ring1"), ("blocks", "plate"), ("blocks", "block1")]:
        assert 200 <= len(parallel_grasps(_part(task, name), gripper)) <= 1000, name
    part = _part("rings", "base")
    sparse = parallel_grasps(part, gripper, GraspConfig(spacing=0.01, approaches=4))
    dense = parallel_grasps(part, gripper, GraspConfig(spacing=0.004, max_per_facet=60, approaches=8))
    assert len(sparse) < len(parallel_grasps(part, gripper)) < len(dense)


def test_grasps_are_deterministic(gripper):
    part = _part("rings", "base")
    config = GraspConfig(max_per_facet=5)
    assert np.array_equal(
        parallel_grasps(part, gripper, config).T_part_tcp, parallel_grasps(part, gripper, config).T_part_tcp
    )


@pytest.mark.parametrize(("task", "name"), [("rings", "base"), ("blocks", "plate"), ("wheel", "wheel")])
def test_suction_cups_sit_inside_their_facets(task, name):
    from dualasm.grasps import Facets, SuctionConfig, suction_grasps

    part = _part(task, name)
    config = SuctionConfig(cup_radius=0.008, max_per_facet=10_000)
    g = suction_grasps(part, config)
    assert len(g) > 0 and np.all(g.width == 0)
    p = g.contacts[:, 0]
    _, distance, tri = trimesh.proximity.closest_point(part.mesh, p)
    assert distance.max() < 1e-9
    approach = g.T_part_tcp[:, :3, 0]
    assert np.allclose(np.einsum("ij,ij->i", approach, part.mesh.face_normals[tri]), -1.0)
    facets = Facets.of(part.mesh)
    for f in np.unique(g.facets[:, 0]):
        sel = g.facets[:, 0] == f
        assert facets.margin(int(f), p[sel]).min() >= config.cup_radius - 1e-12
    bigger = suction_grasps(part, SuctionConfig(cup_radius=0.015, max_per_facet=10_000))
    assert len(bigger) < len(g)
