"""Convex primitives and their unions: the pieces procedural parts are built from."""

from __future__ import annotations

import numpy as np
import trimesh
from numpy.typing import ArrayLike

from ..geometry import Array


def regular_polygon(circumradius: float, sides: int, phase: float = 0.0) -> Array:
    """Vertices ``(sides, 2)`` of a regular polygon centred at the origin."""
    a = phase + 2.0 * np.pi * np.arange(sides) / sides
    return circumradius * np.column_stack([np.cos(a), np.sin(a)])


def prism(polygon: Array, z0: float, z1: float, T: Array | None = None) -> trimesh.Trimesh:
    """Convex prism of a convex 2D polygon ``(k, 2)`` between heights z0 < z1, then moved by ``T``."""
    polygon = np.asarray(polygon, dtype=float)
    k = len(polygon)
    pts = np.vstack([np.column_stack([polygon, np.full(k, z0)]), np.column_stack([polygon, np.full(k, z1)])])
    mesh = trimesh.Trimesh(pts).convex_hull
    if T is not None:
        mesh.apply_transform(T)
    return mesh


def box(lo: ArrayLike, hi: ArrayLike) -> trimesh.Trimesh:
    """Axis-aligned box between corners ``lo`` and ``hi`` [m]."""
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    return trimesh.creation.box(
        extents=hi - lo, transform=trimesh.transformations.translation_matrix((lo + hi) / 2)
    )


def _ray_exit(polygon: Array, u: Array) -> Array:
    """Distance from the origin to a convex polygon's boundary along unit directions ``u (m, 2)``."""
    a, b = polygon, np.roll(polygon, -1, axis=0)
    edge = b - a
    n = np.column_stack([edge[:, 1], -edge[:, 0]])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    h = np.sum(n * a, axis=1)  # support distances, > 0 for an origin inside
    nu = u @ n.T
    with np.errstate(divide="ignore"):
        t = np.where(nu > 1e-12, h / nu, np.inf)
    return t.min(axis=1)


def ring_pieces(
    outer: Array, hole_sides: int, hole_inradius: float, z0: float, z1: float
) -> list[trimesh.Trimesh]:
    """Convex sectors of a prism with a polygonal hole, one per hole edge; their union is the
    outer prism minus the ``hole_sides``-gon prism whose inscribed radius is ``hole_inradius``."""
    outer = np.asarray(outer, dtype=float)
    r_hole = hole_inradius / np.cos(np.pi / hole_sides)
    hole = regular_polygon(r_hole, hole_sides)
    ang_hole = 2.0 * np.pi * np.arange(hole_sides + 1) / hole_sides
    u = np.column_stack([np.cos(ang_hole), np.sin(ang_hole)])
    rim = _ray_exit(outer, u)[:, None] * u
    ang_outer = np.mod(np.arctan2(outer[:, 1], outer[:, 0]), 2.0 * np.pi)
    pieces = []
    for i in range(hole_sides):  # a handful of sectors per part, built once
        inside = (ang_outer > ang_hole[i] + 1e-9) & (ang_outer < ang_hole[i + 1] - 1e-9)
        pts = np.vstack([hole[i], hole[(i + 1) % hole_sides], rim[i], rim[i + 1], outer[inside]])
        pieces.append(prism(pts, z0, z1))
    return pieces


def union(pieces: list[trimesh.Trimesh]) -> trimesh.Trimesh:
    """Watertight union of pieces (manifold3d)."""
    if len(pieces) == 1:
        return pieces[0].copy()
    return trimesh.boolean.union(pieces, engine="manifold")


def difference(a: trimesh.Trimesh, b: trimesh.Trimesh) -> trimesh.Trimesh:
    """Watertight ``a - b`` (manifold3d)."""
    return trimesh.boolean.difference([a, b], engine="manifold")


def frame_z_to(direction: Array, origin: Array) -> Array:
    """A pose whose z axis is ``direction`` and whose origin is ``origin``."""
    from ..geometry import frames_along

    T = np.eye(4)
    T[:3, :3] = frames_along(np.asarray(direction, dtype=float))[0]
    T[:3, 3] = origin
    return T
