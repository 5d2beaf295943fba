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
    if len(path) > 2 and not blocked(check, edge_states(path[0], path[-1], resolution)):
        return path[[0, -1]]
    misses = 0
    for _ in range(attempts):
        if len(path) <= 2 or misses >= patience:
            break
        i, j = np.sort(rng.choice(len(path), 2, replace=False))
        if j - i < 2:
            continue
        if not blocked(check, edge_states(path[i], path[j], resolution)):
            path = np.vstack([path[: i + 1], path[j:]])
            misses = 0
        else:
            misses += 1
    return path


#: States checked in the first batch of an edge; each later batch is twice the one before.
FIRST_BATCH = 8


def blocked(check: Check, states: Array) -> bool:
    """Whether any of ``states`` is invalid, the same answer as checking them all at once, with
    less work when one is: the states in the order that halves the edge again and again (the
    first batch already spread over it, its middle among them, where a shortcut usually meets an
    obstacle), in growing batches, stopping at the first batch with an invalid state."""
    order = spread_order(len(states))
    start, size = 0, FIRST_BATCH
    while start < len(order):
        if np.any(check(states[order[start : start + size]])):
            return True
        start, size = start + size, 2 * size
    return False


def spread_order(n: int) -> np.ndarray:
    """``0 .. n-1`` in the order of successive halvings of the range (van der Corput): each
    prefix spreads over the whole range."""
    if n <= 0:
        return np.zeros(0, dtype=np.int64)
    bits = max(1, int(np.ceil(np.log2(n))))
    k = np.arange(1 << bits)
    reversed_k = np.zeros_like(k)
    for b in range(bits):
        reversed_k |= ((k >> b) & 1) << (bits - 1 - b)
    return reversed_k[reversed_k < n]
