"""Meshes that are one shape turned (or mirrored) and moved, whatever the order of their
vertices: found from their principal axes, aligned point to point and checked vertex by
vertex, so that such copies (a car's four wheels) are decomposed once."""

from __future__ import annotations

from itertools import product

import numpy as np
from scipy.spatial import KDTree

from ..geometry import Array, axis_angle_to_matrix

#: Vertices of the two meshes must meet within this after the alignment [m]: far below what
#: the convex pieces approximate (the Fabrica beam's two cross beams differ by 33 µm).
SAME_M = 5e-5
#: Principal variances this close (relative) leave the axes between them undetermined: the
#: shape is then also tried turned about the third axis, every :data:`TURN_DEG`.
DEGENERATE = 1e-2
TURN_DEG = 5.0
#: Candidate alignments are scored on this many vertices before the best few are refined.
SAMPLE = 256


def same_shape(a: Array, b: Array) -> Array | None:
    """A 3x3 orthogonal ``R`` with ``b ≈ a @ R.T`` (every vertex of each within :data:`SAME_M`
    of one of the other's), for vertex sets ``a``, ``b (n, 3)`` centred on their means; ``None``
    when the two are not the same shape (or do not have as many vertices)."""
    if a.shape != b.shape or len(a) < 4:
        return None
    wa, va = np.linalg.eigh(np.cov(a.T))
    wb, vb = np.linalg.eigh(np.cov(b.T))
    scale = max(float(wa.max()), 1e-300)
    if np.abs(wa - wb).max() > 1e-4 * scale:  # principal variances apart: another shape
        return None
    tree_b = KDTree(b)
    rng = np.random.default_rng(0)
    probe = a[rng.choice(len(a), min(SAMPLE, len(a)), replace=False)]
    candidates = [vb @ np.diag(s) @ va.T for s in product((1.0, -1.0), repeat=3)]
    gaps = np.diff(wa) / scale
    for k, gap in enumerate(gaps):
        if gap < DEGENERATE:  # axes k and k + 1 undetermined: turn about the remaining one
            axis = va[:, 2 if k == 0 else 0]
            turns = axis_angle_to_matrix(axis, np.radians(np.arange(0.0, 360.0, TURN_DEG)))
            candidates = [R @ T for R in candidates for T in turns]
            break  # (all three alike, a ball-like shape: these turns only; a miss decomposes it anew)
    scores = [float(tree_b.query(probe @ R.T)[0].max()) for R in candidates]
    for i in np.argsort(scores)[:4]:
        R = _refine(a, b, tree_b, candidates[i])
        if R is not None:
            return R
    return None


def _refine(a: Array, b: Array, tree_b: KDTree, R: Array, rounds: int = 12) -> Array | None:
    """Closest points, then the best orthogonal map of ``a`` onto them (keeping ``R``'s
    handedness), until every vertex meets; ``None`` when they do not."""
    det = np.sign(np.linalg.det(R))
    for _ in range(rounds):
        d, j = tree_b.query(a @ R.T)
        if d.max() <= SAME_M:
            back, _ = KDTree(a @ R.T).query(b)
            return R if back.max() <= SAME_M else None
        u, _, vt = np.linalg.svd(b[j].T @ a)
        R = u @ np.diag([1.0, 1.0, det * np.sign(np.linalg.det(u @ vt))]) @ vt
    return None
