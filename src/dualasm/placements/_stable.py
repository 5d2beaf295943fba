"""Stable placements of a part on the table, the grasps the table leaves free in each, and the
regrasp graph over them."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import trimesh

from ..collision import ConvexSet, hands_free
from ..geometry import Array, axis_angle_to_matrix, make_pose, transform_points
from ..grasps import GraspSet
from ..parts import Part
from ..robot import GripperConfig


@dataclass(frozen=True, eq=False)
class Placements:
    """The ways a part can rest on the table, most stable (lowest centre of mass) first."""

    part: str
    T_table_part: Array = field(repr=False)
    """``(k, 4, 4)`` resting poses at the table frame's origin (any turn about z and any xy
    shift is as stable)."""
    margin: Array = field(repr=False)
    """``(k,)`` stability margin: centre of mass projection to the support polygon's edge [m]."""
    grasps: np.ndarray = field(repr=False)
    """``(k, g) bool``: grasps the table leaves free in each placement."""

    def __len__(self) -> int:
        return len(self.margin)


def rest_pose(part: Part, down: Array) -> Array:
    """The pose that rests ``part`` on its face with outward normal ``down`` (part frame)."""
    target = np.array([0.0, 0.0, -1.0])
    axis = np.cross(down, target)
    s, c = np.linalg.norm(axis), float(np.dot(down, target))
    if s < 1e-12:
        R = np.eye(3) if c > 0 else axis_angle_to_matrix(np.array([1.0, 0.0, 0.0]), np.pi)
    else:
        R = axis_angle_to_matrix(axis / s, np.arctan2(s, c))
    T = make_pose(R, np.zeros(3))
    T[2, 3] = -transform_points(T, part.mesh.vertices)[:, 2].min()
    return T


def stable_placements(
    part: Part, grasps: GraspSet, gripper: GripperConfig, table_clearance: float = 0.0
) -> Placements:
    """Every resting face of ``part`` (see ``Part.resting``) and the grasps that the table (the
    plane z = ``table_clearance`` and below) leaves free in it."""
    faces = part.resting
    T = np.array([rest_pose(part, n) for n in faces.normals]).reshape(-1, 4, 4)
    slab = trimesh.creation.box(
        (10.0, 10.0, 1.0), trimesh.transformations.translation_matrix((0, 0, table_clearance - 0.5))
    )
    free = hands_free(gripper, grasps.T_part_tcp, grasps.width, ConvexSet([slab]), T_world_frame=T)
    return Placements(part.name, T, faces.margins.copy(), free)


def regrasp_graph(placements: Placements):
    """``networkx.Graph``: a node per placement, an edge where some grasp is free in both
    (attribute ``grasps``: their indices), so a part can be picked in one and set down in the other."""
    import networkx as nx

    graph = nx.Graph()
    for k in range(len(placements)):
        graph.add_node(k, margin=float(placements.margin[k]), grasps=int(placements.grasps[k].sum()))
    for a in range(len(placements)):
        for b in range(a + 1, len(placements)):
            shared = np.flatnonzero(placements.grasps[a] & placements.grasps[b])
            if len(shared):
                graph.add_edge(a, b, grasps=shared)
    return graph


def nearest_placement(placements: Placements, T_table_part: Array) -> int:
    """The placement whose down direction matches a resting pose's."""
    down = T_table_part[:3, :3].T @ np.array([0.0, 0.0, -1.0])
    downs = np.einsum("kji,j->ki", placements.T_table_part[:, :3, :3], np.array([0.0, 0.0, -1.0]))
    return int(np.argmax(downs @ down))
