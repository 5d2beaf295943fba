"""Resting faces of a part on a flat table: convex-hull facets under which the centre of
mass projects inside the facet, with a margin. The placements module builds on these."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh
from scipy.spatial import ConvexHull

from ..geometry import Array


@dataclass(frozen=True)
class RestingFaces:
    """The faces a part can rest on, lowest centre of mass first."""

    normals: Array
    """Outward unit normals ``(k, 3)``, part frame: the part rests with this normal pointing down."""
    margins: Array
    """Distance ``(k,)`` [m] from the centre of mass's projection to the facet boundary."""
    heights: Array
    """Height ``(k,)`` [m] of the centre of mass above the table when resting on the facet."""


def resting_faces(mesh: trimesh.Trimesh, com: Array, min_margin: float = 1e-3) -> RestingFaces:
    """Hull facets (coplanar face groups) whose centre-of-mass projection lies at least
    ``min_margin`` [m] inside them."""
    hull = mesh.convex_hull
    groups = _coplanar_groups(hull)
    normals, margins, heights = [], [], []
    group = np.repeat(np.arange(len(groups)), [len(f) for f in groups])
    area = np.bincount(group, weights=hull.area_faces[np.concatenate(groups)], minlength=len(groups))
    # a projection min_margin inside a facet has a disc of that radius around it in the facet:
    # a smaller facet cannot hold the part (a curved part's hull has thousands of those)
    for faces in (g for g, a in zip(groups, area, strict=True) if a >= np.pi * min_margin**2):
        n = hull.face_normals[faces[0]]
        plane_point = hull.vertices[hull.faces[faces[0], 0]]
        h = float(np.dot(plane_point - com, n))
        if h <= 0:
            continue
        p = com + h * n
        margin = _inside_margin(hull, faces, n, p)
        if margin >= min_margin:
            normals.append(n)
            margins.append(margin)
            heights.append(h)
    order = np.argsort(np.asarray(heights), kind="stable")
    return RestingFaces(np.asarray(normals)[order], np.asarray(margins)[order], np.asarray(heights)[order])


def _coplanar_groups(hull: trimesh.Trimesh) -> list[np.ndarray]:
    grouped = [np.asarray(f) for f in hull.facets]
    seen = np.zeros(len(hull.faces), dtype=bool)
    for f in grouped:
        seen[f] = True
    grouped += [np.array([i]) for i in np.flatnonzero(~seen)]
    return grouped


def _inside_margin(hull: trimesh.Trimesh, faces: np.ndarray, n: Array, p: Array) -> float:
    """Signed distance from ``p`` (on the facet's plane) to the boundary of the facet's polygon."""
    pts = hull.vertices[np.unique(hull.faces[faces])]
    u = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
    u /= np.linalg.norm(u)
    v = np.cross(n, u)
    xy = np.column_stack([(pts - p) @ u, (pts - p) @ v])
    ring = xy[ConvexHull(xy).vertices]  # counter-clockwise
    a, b = ring, np.roll(ring, -1, axis=0)
    edge = b - a
    normal = np.column_stack([edge[:, 1], -edge[:, 0]]) / np.linalg.norm(edge, axis=1, keepdims=True)
    return float(np.min(np.sum(normal * a, axis=1)))  # outward normals (dy, -dx): n·a > 0 inside
