"""Whether a part translated along a straight line meets another, in a few collision queries.

The volume a closed mesh sweeps as it moves along ``d`` from offset ``lo`` to ``hi`` is bounded by
its faces facing back (``n·d <= 0``) at ``lo``, its faces facing ahead (``n·d > 0``) at ``hi``,
and the quads its silhouette edges (between a face facing back and one facing ahead) sweep. When
the part is clear of the other at ``lo``, they meet on the way exactly when the other's surface
crosses the swept silhouette, or the part at ``hi`` meets the other, or a whole component of the
other lies inside the swept volume: one coal collision of the silhouette's quads, one of the
part at ``hi``, and one segment per component. Unlike stepping the part forward, no wall is too
thin to be seen, and the cost stays that of a few queries however far the part slides past
faces near it (a shaft along its bore)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import coal  # pyright: ignore[reportMissingImports]  # compiled, found via a .pth
import numpy as np
import trimesh

from ..geometry import Array


@dataclass(frozen=True, eq=False)
class Swept:
    """A mesh ready to be swept: its vertices, faces, face normals and each edge's two faces."""

    vertices: Array
    faces: np.ndarray

    @cached_property
    def normals(self) -> Array:
        v = self.vertices[self.faces]
        n = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])
        return n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)

    @cached_property
    def _edges(self) -> tuple[np.ndarray, np.ndarray]:
        """``(e, 2)`` vertex pairs and ``(e, 2)`` their faces, ``-1`` where an edge has one (an
        open seam); an edge of more than two faces is listed once per pair of its faces."""
        mesh = trimesh.Trimesh(self.vertices, self.faces, process=False)
        pairs, edges = mesh.face_adjacency, mesh.face_adjacency_edges
        single = trimesh.grouping.group_rows(mesh.edges_sorted, require_count=1)
        open_edges = mesh.edges_sorted[single]
        open_faces = np.c_[mesh.edges_face[single], np.full(len(single), -1)]
        return (
            np.vstack([edges, open_edges]).astype(np.int64),
            np.vstack([pairs, open_faces]).astype(np.int64),
        )

    @cached_property
    def components(self) -> Array:
        """One vertex of each connected piece of the surface."""
        mesh = trimesh.Trimesh(self.vertices, self.faces, process=False)
        groups = trimesh.graph.connected_components(mesh.face_adjacency, nodes=np.arange(len(self.faces)))
        return self.vertices[[self.faces[g[0], 0] for g in groups]]

    def silhouette(self, d: Array, lo: float, hi: float) -> coal.BVHModelOBBRSS | None:
        """The quads the silhouette edges along ``d`` sweep from offset ``lo`` to ``hi`` (every
        edge of an open seam is on it); ``None`` when there is none."""
        ahead = self.normals @ d > 0.0
        edges, faces = self._edges
        side = np.where(faces[:, 1] < 0, ~ahead[faces[:, 0]], ahead[faces[:, 1]])
        used, pairs = np.unique(edges[ahead[faces[:, 0]] != side], return_inverse=True)
        if not len(used):
            return None
        a, b = pairs.reshape(-1, 2).T  # the silhouette's edges, as indices into its own vertices
        n, v = len(used), self.vertices[used]
        quads = np.vstack([np.c_[a, b, b + n], np.c_[a, b + n, a + n]])
        return bvh(np.vstack([v + lo * d, v + hi * d]), quads)

    def segments_hit(self, points: Array, d: Array, lo: float, hi: float) -> bool:
        """Whether any of ``points``, moved back along ``d`` by ``lo`` to ``hi``, crosses a face
        (the point lies in the swept volume, for a point outside the mesh at both ends)."""
        v = self.vertices[self.faces]  # (f, 3, 3)
        e1, e2 = v[:, 1] - v[:, 0], v[:, 2] - v[:, 0]
        p = np.cross(-d, e2)
        det = np.einsum("ij,ij->i", e1, p)
        ok = np.abs(det) > 1e-18
        inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
        for q in points:
            s = q - lo * d - v[:, 0]
            u = np.einsum("ij,ij->i", s, p) * inv
            qv = np.cross(s, e1)
            w = (-d @ qv.T) * inv
            t = np.einsum("ij,ij->i", e2, qv) * inv
            if np.any(ok & (u >= 0) & (w >= 0) & (u + w <= 1) & (t >= 0) & (t <= hi - lo)):
                return True
        return False


def bvh(vertices: Array, faces: np.ndarray) -> coal.BVHModelOBBRSS:
    """A coal BVH of a triangle mesh."""
    model = coal.BVHModelOBBRSS()
    model.beginModel(len(faces), len(vertices))
    model.addVertices(np.asarray(vertices, dtype=float))
    model.addTriangles(np.asarray(faces, dtype=np.int64))
    model.endModel()
    return model


_IDENTITY = coal.Transform3s()


def sweep_meets(
    moving: Swept,
    moving_model,
    still: Swept,
    still_model,
    d: Array,
    lo: float,
    hi: float,
    *,
    at_end: bool = True,
) -> bool:
    """Whether ``moving``, clear of ``still`` at offset ``lo`` along unit ``d``, meets it (their
    interiors overlap, or their surfaces touch) on its way to offset ``hi``; ``*_model`` are their
    coal BVHs (``moving``'s as it is at offset 0). Without ``at_end``, the caller knows that
    ``moving`` is clear of ``still`` at ``hi`` too (past it)."""
    if hi <= lo:
        return False
    quads = moving.silhouette(d, lo, hi)
    if quads is not None and _collide(quads, _IDENTITY, still_model):
        return True
    if not at_end:  # the part at ``hi`` is known to be past the other
        return moving.segments_hit(still.components, d, lo, hi)
    end = coal.Transform3s()
    end.setTranslation(hi * np.asarray(d, dtype=float))
    return _collide(moving_model, end, still_model) or moving.segments_hit(still.components, d, lo, hi)


def _collide(a, T_a, b) -> bool:
    req, res = coal.CollisionRequest(), coal.CollisionResult()
    req.num_max_contacts = 1
    return coal.collide(a, T_a, b, _IDENTITY, req, res) > 0
