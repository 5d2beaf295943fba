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


def depth_inside(piece: trimesh.Trimesh, points: Array) -> Array:
    """``(n,)`` how far [m] each point lies inside the convex ``piece`` (0 outside)."""
    normals = np.asarray(piece.face_normals)
    offsets = np.einsum("ij,ij->i", normals, np.asarray(piece.triangles)[:, 0])
    lo, hi = piece.bounds
    near = np.all((points >= lo) & (points <= hi), axis=1)
    depth = np.zeros(len(points))
    if near.any():
        gap = offsets[None, :] - points[near] @ normals.T  # (n, faces): >= 0 inside every plane
        depth[near] = np.maximum(gap.min(axis=1), 0.0)
    return depth


def piece_overlaps(task: Task, touching: list[tuple[str, str]]) -> list[Overlap]:
    """For every pair of parts in contact (``touching``, by name; each pair both ways), how deep
    the first's convex pieces reach into the second's surface at the assembled pose; the
    deepest first."""
    names = [p.name for p in task.parts]
    placed = {n: task.T_asm_part(n) for n in names}
    surfaces = {}
    for n in names:
        mesh = task.part(n).part.mesh
        samples = trimesh.sample.sample_surface(mesh, SURFACE_SAMPLES, seed=0)[0]
        points = np.vstack([mesh.vertices, samples])
        surfaces[n] = points @ placed[n][:3, :3].T + placed[n][:3, 3]
    out = []
    for part, mate in {*touching, *((b, a) for a, b in touching)}:
        depth = 0.0
        for piece in task.part(part).part.pieces:
            moved = piece.copy()
            moved.apply_transform(placed[part])
            depth = max(depth, float(depth_inside(moved, surfaces[mate]).max(initial=0.0)))
        out.append(Overlap(part, mate, depth))
    return sorted(out, key=lambda o: (-o.depth, o.part, o.mate))
