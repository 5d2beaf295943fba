import networkx as nx
import numpy as np
import pytest
import trimesh
from scipy.spatial import ConvexHull, Delaunay

from dualasm.geometry import transform_points
from dualasm.grasps import parallel_grasps
from dualasm.parts import Part
from dualasm.placements import nearest_placement, regrasp_graph, stable_placements
from dualasm.task import load_task


@pytest.fixture(scope="module")
def gripper(nextage):
    return nextage.arm("left").gripper


@pytest.mark.parametrize(
    ("task", "name"), [("rings", "base"), ("rings", "ring1"), ("wheel", "bolt"), ("peg", "peg")]
)
def test_placements_rest_with_the_com_over_the_support(task, name, gripper):
    part = load_task(task).part(name).part
    pl = stable_placements(part, parallel_grasps(part, gripper), gripper)
    assert len(pl) >= 2
    for T, margin in zip(pl.T_table_part, pl.margin, strict=True):
        v = transform_points(T, part.mesh.convex_hull.vertices)
        assert abs(v[:, 2].min()) < 1e-9  # resting on the table
        support = v[v[:, 2] < 1e-6][:, :2]
        com = transform_points(T, part.com[None])[0, :2]
        assert Delaunay(support[ConvexHull(support).vertices]).find_simplex(com) >= 0
        assert margin > 0


@pytest.mark.parametrize("extents", [(0.02, 0.04, 0.06), (0.03, 0.03, 0.08)])
def test_most_stable_placement_matches_trimesh(extents, gripper):
    mesh = trimesh.creation.box(extents)
    part = Part.from_trimesh("box", mesh, [mesh])
    pl = stable_placements(part, parallel_grasps(part, gripper), gripper)
    transforms, probabilities = trimesh.poses.compute_stable_poses(mesh, n_samples=200)
    theirs = transforms[np.argmax(probabilities)][:3, :3].T @ [0, 0, -1]
    ours = pl.T_table_part[0][:3, :3].T @ [0, 0, -1]
    assert abs(np.dot(theirs, ours)) > 1 - 1e-6


def test_table_frees_grasps_and_the_regrasp_graph(gripper):
    part = load_task("rings").part("base").part
    grasps = parallel_grasps(part, gripper)
    pl = stable_placements(part, grasps, gripper)
    assert pl.grasps.shape == (len(pl), len(grasps))
    assert pl.grasps.any(axis=1).all() and not pl.grasps.all()
    graph = regrasp_graph(pl)
    assert isinstance(graph, nx.Graph) and graph.number_of_nodes() == len(pl)
    for a, b, data in graph.edges(data=True):
        assert np.all(pl.grasps[a, data["grasps"]] & pl.grasps[b, data["grasps"]])
    assert nx.is_connected(graph)
    assert nearest_placement(pl, pl.T_table_part[2]) == 2
