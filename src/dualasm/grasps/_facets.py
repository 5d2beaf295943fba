"""Planar facets of a mesh: coplanar face groups, points sampled on them away from their edges,
and how far a point lies inside its facet."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import trimesh

from ..geometry import Array, frames_along


@dataclass(frozen=True, eq=False)
class Facets:
    faces: tuple[np.ndarray, ...] = field(repr=False)
    """Face indices of each facet."""
    normal: Array = field(repr=False)
    """``(f, 3)`` outward unit normals."""
    face_facet: np.ndarray = field(repr=False)
    """``(n_faces,)`` facet of each face."""
    mesh: trimesh.Trimesh = field(repr=False)

    @classmethod
    def of(cls, mesh: trimesh.Trimesh) -> Facets:
        groups = [np.asarray(f) for f in mesh.facets]
        face_facet = np.full(len(mesh.faces), -1)
        for i, f in enumerate(groups):  # the multi-face facets: tens, even on a curved part
            face_facet[f] = i
        single = np.flatnonzero(face_facet < 0)  # every other face is a facet of its own
        face_facet[single] = len(groups) + np.arange(len(single))
        groups += list(single[:, None])
        first = np.array([f[0] for f in groups], dtype=np.int64)
        return cls(tuple(groups), mesh.face_normals[first], face_facet, mesh)

    @property
    def area(self) -> Array:
        """``(f,)`` area [m²] of each facet."""
        area = np.bincount(self.face_facet, weights=self.mesh.area_faces, minlength=len(self))
        return area.astype(np.float64)

    def __len__(self) -> int:
        return len(self.faces)

    def _frame(self, f: int) -> tuple[Array, Array]:
        """Origin and in-plane axes ``(3,)``, ``(2, 3)`` of facet f."""
        R = frames_along(self.normal[f][None])[0]
        origin = self.mesh.vertices[self.mesh.faces[self.faces[f][0], 0]]
        return origin, R[:, :2].T

    def margin(self, f: int, points: Array) -> Array:
        """Distance ``(n,)`` [m] of points on facet f's plane to its boundary (negative outside)."""
        origin, axes = self._frame(f)
        tri = (self.mesh.triangles[self.faces[f]] - origin) @ axes.T  # (t, 3, 2)
        xy = (np.asarray(points) - origin) @ axes.T
        a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
        s1, s2, s3 = _cross2(a, b, xy), _cross2(b, c, xy), _cross2(c, a, xy)
        inside = np.any(((s1 >= 0) & (s2 >= 0) & (s3 >= 0)) | ((s1 <= 0) & (s2 <= 0) & (s3 <= 0)), axis=1)
        ends = (self.mesh.vertices[self._boundary(f)] - origin) @ axes.T  # (e, 2, 2)
        d = _segment_distance(xy, ends[:, 0], ends[:, 1]).min(axis=1)
        return np.where(inside, d, -d)

    def _boundary(self, f: int) -> np.ndarray:
        """Boundary edges ``(e, 2)`` (vertex indices) of facet f: edges used by one of its faces."""
        tri = self.mesh.faces[self.faces[f]]
        edges = np.sort(np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]]), axis=1)
        unique, counts = np.unique(edges, axis=0, return_counts=True)
        return unique[counts == 1]

    def sample(self, f: int, spacing: float, edge_margin: float) -> Array:
        """Grid points ``(n, 3)`` on facet f, ``spacing`` [m] apart, at least ``edge_margin`` [m]
        inside its boundary. The grid is centred on the facet so symmetric facets sample
        symmetrically."""
        origin, axes = self._frame(f)
        tri = (self.mesh.triangles[self.faces[f]] - origin) @ axes.T
        lo, hi = tri.reshape(-1, 2).min(axis=0), tri.reshape(-1, 2).max(axis=0)
        centre = (lo + hi) / 2
        half = np.floor((hi - lo) / 2 / spacing)
        gx = centre[0] + spacing * np.arange(-half[0], half[0] + 1)
        gy = centre[1] + spacing * np.arange(-half[1], half[1] + 1)
        xy = np.stack(np.meshgrid(gx, gy, indexing="ij"), axis=-1).reshape(-1, 2)
        pts = origin + xy @ axes
        return pts[self.margin(f, pts) >= edge_margin]


def sample_facets(
    facets: Facets,
    spacing: float,
    edge_margin: float,
    cap: int,
    rng: np.random.Generator,
    near: Array | None = None,
    max_distance: float = np.inf,
) -> tuple[Array, np.ndarray]:
    """Grid points ``(n, 3)`` on every facet and the facet of each ``(n,)``: at most ``cap`` per
    facet (a seeded choice), optionally only those within ``max_distance`` of ``near``."""
    points, which = [np.zeros((0, 3))], [np.zeros(0, dtype=np.int64)]
    # a point edge_margin inside a facet has a disc of that radius around it in the facet, so a
    # smaller facet has none (a curved part's thousands of single-triangle facets drop out here)
    roomy = np.flatnonzero(facets.area >= np.pi * edge_margin**2).tolist()
    for f in roomy:  # the facets that can hold a point: tens, each sampled with numpy
        pts = facets.sample(f, spacing, edge_margin)
        if near is not None:
            pts = pts[np.linalg.norm(pts - near, axis=1) <= max_distance]
        if len(pts) > cap:
            pts = pts[np.sort(rng.choice(len(pts), cap, replace=False))]
        points.append(pts)
        which.append(np.full(len(pts), f))
    return np.concatenate(points), np.concatenate(which)


def _cross2(u: Array, v: Array, w: Array) -> Array:
    """z of (v - u) x (w - u) for triangle edges ``u, v (t, 2)`` and points ``w (n, 2)`` -> ``(n, t)``."""
    return (v[None, :, 0] - u[None, :, 0]) * (w[:, None, 1] - u[None, :, 1]) - (
        v[None, :, 1] - u[None, :, 1]
    ) * (w[:, None, 0] - u[None, :, 0])


def _segment_distance(p: Array, a: Array, b: Array) -> Array:
    """Distances ``(n, e)`` from 2D points ``(n, 2)`` to segments ``a, b (e, 2)``."""
    ab = b - a
    t = np.clip(
        np.einsum("nej,ej->ne", p[:, None] - a[None], ab) / np.maximum(np.sum(ab * ab, axis=1), 1e-30), 0, 1
    )
    closest = a[None] + t[..., None] * ab[None]
    return np.linalg.norm(p[:, None] - closest, axis=-1)
