"""How well convex pieces fit at the assembled pose: how deep one part's pieces reach into a
mate it touches. A tight fit (a tenon in a mortise) must not be filled in by its mate's pieces:
that would make the fast checker and a physics replay see a collision where CAD has none."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh

from ..geometry import Array
from ..task import Task

#: Points sampled on a mate's surface, besides its vertices (seeded).
SURFACE_SAMPLES = 4000


@dataclass(frozen=True)
class Overlap:
    part: str
    """Whose pieces reach into ``mate``."""
    mate: str
    depth: float
    """How deep [m] the deepest point of ``mate``'s surface lies inside ``part``'s pieces."""


def depth_inside(piece: trimesh.Trimesh, points: Array, grow: float = 0.0) -> Array:
    """``(n,)`` how far [m] each point lies inside the convex ``piece`` grown by ``grow`` [m]
    (its faces moved out that far; 0 outside)."""
    normals = np.asarray(piece.face_normals)
    offsets = np.einsum("ij,ij->i", normals, np.asarray(piece.triangles)[:, 0]) + grow
    lo, hi = piece.bounds
    near = np.all((points >= lo - grow) & (points <= hi + grow), axis=1)
    depth = np.zeros(len(points))
    if near.any():
        gap = offsets[None, :] - points[near] @ normals.T  # (n, faces): >= 0 inside every plane
        depth[near] = np.maximum(gap.min(axis=1), 0.0)
    return depth


def surfaces(task: Task, *, corners: bool = False) -> dict[str, tuple[Array, Array]]:
    """Each part's surface at its assembled pose: its vertices and seeded samples, and the
    outward normals there ``((n, 3), (n, 3))``, assembly frame. With ``corners``, each face's
    corners (a hair inside it) in place of the vertices, with the face's normal (a vertex's own
    normal, averaged over a box's corner, points along its diagonal)."""
    out = {}
    for p in task.parts:
        mesh, T = p.part.mesh, task.T_asm_part(p.name)
        samples, faces = trimesh.sample.sample_surface(mesh, SURFACE_SAMPLES, seed=0)[:2]
        if corners:
            triangles = np.asarray(mesh.triangles)
            inside = 0.999 * triangles + 0.001 * triangles.mean(axis=1, keepdims=True)
            points = np.vstack([inside.reshape(-1, 3), samples])
            normals = np.vstack([np.repeat(mesh.face_normals, 3, axis=0), mesh.face_normals[faces]])
        else:
            points = np.vstack([mesh.vertices, samples])
            normals = np.vstack([mesh.vertex_normals, mesh.face_normals[faces]])
        out[p.name] = (points @ T[:3, :3].T + T[:3, 3], normals @ T[:3, :3].T)
    return out


def piece_overlaps(
    task: Task, touching: list[tuple[str, str]], pieces: dict[str, list[trimesh.Trimesh]] | None = None
) -> list[Overlap]:
    """For every pair of parts in contact (``touching``, by name; each pair both ways), how deep
    the first's convex pieces (``pieces`` by part where given, else its own) reach into the
    second's surface at the assembled pose; the deepest first."""
    names = [p.name for p in task.parts]
    placed = {n: task.T_asm_part(n) for n in names}
    outside = {n: points for n, (points, _) in surfaces(task).items()}
    out = []
    for part, mate in {*touching, *((b, a) for a, b in touching)}:
        depth = 0.0
        for piece in pieces[part] if pieces is not None else task.part(part).part.pieces:
            moved = piece.copy()
            moved.apply_transform(placed[part])
            depth = max(depth, float(depth_inside(moved, outside[mate]).max(initial=0.0)))
        out.append(Overlap(part, mate, depth))
    return sorted(out, key=lambda o: (-o.depth, o.part, o.mate))
