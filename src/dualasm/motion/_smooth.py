"""Shortcut smoothing: replace a stretch of a path by a straight edge when that edge is valid.
Each accepted shortcut is a straight line between two points of the path, so the path
never gets longer."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..config import check_fields
from ..geometry import Array
from ._rrt import Check, edge_states


@dataclass(frozen=True)
class SmoothConfig:
    attempts: int = 100
    """Random shortcuts tried at most per path."""
    patience: int = 8
    """Stop after this many rejected shortcuts in a row."""

    def __post_init__(self) -> None:
        check_fields(self, non_negative=("attempts",), positive=("patience",))


def path_length(path: Array) -> float:
    return float(np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1)))


def shortcut(
    path: Array,
    *,
    check: Check,
    rng: np.random.Generator,
    attempts: int = 100,
    resolution: float = 0.02,
    patience: int = 8,
) -> Array:
    """Try the straight edge from end to end, then up to ``attempts`` random shortcuts between
    waypoints of ``path`` ``(k, d)``, stopping after ``patience`` rejected ones in a row; every
    edge of the result is checked state by state at ``resolution`` [rad]."""
    path = np.asarray(path, dtype=float)
    if len(path) > 2 and not np.any(check(edge_states(path[0], path[-1], resolution))):
        return path[[0, -1]]
    misses = 0
    for _ in range(attempts):
        if len(path) <= 2 or misses >= patience:
            break
        i, j = np.sort(rng.choice(len(path), 2, replace=False))
        if j - i < 2:
            continue
        if not np.any(check(edge_states(path[i], path[j], resolution))):
            path = np.vstack([path[: i + 1], path[j:]])
            misses = 0
        else:
            misses += 1
    return path
