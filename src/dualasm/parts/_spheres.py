"""Spheres that cover a solid: the fast checker's model of robot links and held parts."""

from __future__ import annotations

import numpy as np
import trimesh


def cell_size_for(mesh: trimesh.Trimesh, largest: float = 0.04) -> float:
    """Target grid cell [m]: the solid's smallest extent, within [0.01, ``largest``]
    (thin solids get small cells, so their spheres stay thin)."""
    return float(np.clip(np.min(mesh.extents), 0.01, largest))


def cover_with_spheres(
    mesh: trimesh.Trimesh, cell: float | None = None, spacing: float | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Centres ``(k, 3)`` and radii ``(k,)`` of spheres whose union contains ``mesh``'s solid.

    The solid's bounding box is cut into a grid of about ``cell`` [m] (default
    :func:`cell_size_for`); every cell holding part of the solid gets the sphere through its
    corners. A cell's sphere holds the whole cell, so the spheres hold the solid; a check on
    dense surface samples (``spacing`` [m]) grows a sphere should sampling have missed a cell.
    """
    cell = cell_size_for(mesh) if cell is None else cell
    spacing = float(np.clip(np.min(mesh.extents) / 4, 0.001, 0.005)) if spacing is None else spacing
    lo, hi = mesh.bounds
    counts = np.maximum(1, np.ceil((hi - lo) / cell - 1e-9)).astype(int)
    size = (hi - lo) / counts
    points = _solid_points(mesh, spacing)
    index = np.minimum(((points - lo) / size).astype(int), counts - 1)
    occupied = np.unique(index, axis=0)
    centres = lo + (occupied + 0.5) * size
    radii = np.full(len(centres), np.linalg.norm(size) / 2)
    return _grow_to_cover(mesh, centres, radii, spacing)


def _solid_points(mesh: trimesh.Trimesh, spacing: float) -> np.ndarray:
    """Grid points inside the solid, surface samples at about ``spacing`` and the vertices."""
    lo, hi = mesh.bounds
    step = max(spacing, float(np.prod(hi - lo) / 100_000) ** (1 / 3))
    axes = [np.arange(a, b + step, step) for a, b in zip(lo, hi, strict=True)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    inside = grid[mesh.contains(grid)] if mesh.is_watertight else grid[:0]
    n_surface = int(np.ceil(mesh.area / spacing**2)) + 1
    surface = trimesh.sample.sample_surface(mesh, n_surface, seed=0)[0]
    return np.vstack([inside, surface, mesh.vertices])


#: Points checked against every sphere at once: bounds the distance matrix (a robot's large
#: link meshes have some 10^5 samples against 10^3 spheres).
CHUNK = 4096


def _grow_to_cover(mesh: trimesh.Trimesh, centres: np.ndarray, radii: np.ndarray, spacing: float):
    """Each surface sample (and vertex) no sphere holds grows the sphere nearest to holding it."""
    n = int(np.ceil(4.0 * mesh.area / spacing**2)) + 1
    surface = trimesh.sample.sample_surface(mesh, n, seed=1)[0]
    check = np.vstack([surface, mesh.vertices])
    grown = radii.copy()
    for start in range(0, len(check), CHUNK):
        d = np.linalg.norm(check[start : start + CHUNK, None] - centres[None], axis=-1)
        outside = np.all(d > radii[None], axis=1)  # against the spheres as they were: chunks agree
        if outside.any():
            nearest = np.argmin(d[outside] - radii[None], axis=1)
            np.maximum.at(grown, nearest, d[outside, nearest] + spacing)
    return centres, grown


def cover_cylinder(radius: float, length: float) -> tuple[np.ndarray, np.ndarray]:
    """Spheres on the axis of a z-aligned cylinder centred at the origin: ``k`` spheres spaced
    ``t <= radius`` apart, each of radius sqrt(r^2 + (t/2)^2), hold the cylinder exactly
    (every cross-section disc and both end caps lie inside)."""
    k = max(1, int(np.ceil(length / radius)))
    t = length / k
    z = -length / 2 + t * (np.arange(k) + 0.5)
    centres = np.column_stack([np.zeros(k), np.zeros(k), z])
    return centres, np.full(k, np.hypot(radius, t / 2) * (1 + 1e-6))
