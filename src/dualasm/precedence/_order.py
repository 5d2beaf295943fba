"""An assembly order from the blocking graph: a disassembly search (a part may leave when it
touches the parts still there and some direction frees it from all of them; the smallest such
part goes first, so the largest tends to stay to the end as the base), reversed; each added
part's removal direction is the free axis of the product's frame farthest from every blocked
direction (CAD frames follow the product's axes), else the middle of its free cone."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import DualasmError
from ..geometry import Array
from ._blocking import BlockingGraph
from ._product import Product


@dataclass(frozen=True)
class OrderStep:
    part: int
    """The part added (an index into the product)."""
    removal: Array
    """``(3,)`` its removal direction from the parts before it, product frame."""
    free: Array
    """``(k, 3)`` every candidate direction that frees it from them (its free cone, sampled)."""
    depth: float
    """How far [m] it reaches into the parts before it that it touches, along ``removal``."""


@dataclass(frozen=True)
class AssemblyOrder:
    base: int
    """The part every other one is added to."""
    steps: tuple[OrderStep, ...]
    """First to last; step 1 adds its part to the base."""

    @property
    def parts(self) -> list[int]:
        return [self.base, *(s.part for s in self.steps)]


def clearance(dirs: Array, free: np.ndarray) -> Array:
    """``(k,)`` for each free direction, the angle [rad] to the nearest blocked one (π: none)."""
    if free.all():
        return np.full(int(free.sum()), np.pi)
    cos = np.clip(dirs[free] @ dirs[~free].T, -1.0, 1.0)
    return np.arccos(cos.max(axis=1))


def removal_direction(dirs: Array, free: np.ndarray) -> Array:
    """The removal a person would name: the free axis of the product's frame (±x, ±y, ±z) farthest
    from every blocked direction; with no free axis, the free direction farthest from them (the
    middle of the free cone); with nothing blocked, +z."""
    if not free.any():
        raise ValueError("no free direction")
    if free.all():
        return np.array([0.0, 0.0, 1.0])
    room = clearance(dirs, free)
    candidates = dirs[free]
    axis = np.isclose(np.abs(candidates).max(axis=1), 1.0, atol=1e-9)
    pick = np.where(axis, room, -1.0) if axis.any() else room
    return candidates[int(np.argmax(pick))]


def _depth(product: Product, part: int, before: list[int], d: Array) -> float:
    """How far ``part`` reaches into the parts ``before`` along ``d``: the overlap of their
    extents projected on ``d`` [m]."""
    own = product.meshes[part].vertices @ d
    theirs = np.concatenate([product.meshes[j].vertices @ d for j in before])
    return float(max(theirs.max() - own.min(), 0.0))


def assembly_order(product: Product, graph: BlockingGraph) -> AssemblyOrder:
    """An order in which every part can be added to the ones before it along a straight line;
    a search over disassemblies (smallest parts out first), backtracking from dead ends."""
    n = len(product)
    volume = np.array([m.volume for m in product.meshes])

    def search(present: list[int]) -> list[int] | None:
        if len(present) == 1:
            return present
        movable = [  # free to leave the rest, and touching it (so it was held in place)
            i
            for i in present
            if graph.free(i, present).any() and graph.contacts[i, [j for j in present if j != i]].any()
        ]
        for i in sorted(movable, key=lambda k: (volume[k], k)):
            rest = search([j for j in present if j != i])
            if rest is not None:
                return [*rest, i]
        return None

    order = search(list(range(n)))
    if order is None:
        stuck = [product.names[i] for i in range(n) if not graph.free(i, list(range(n))).any()]
        raise DualasmError(
            "no part order assembles this product by straight moves "
            f"(in the finished product, {', '.join(stuck) or 'every part'} cannot move at all)"
        )
    steps = []
    for k in range(1, n):
        part, before = order[k], order[:k]
        free = graph.free(part, before)
        d = removal_direction(graph.directions, free)
        mates = [j for j in before if graph.contacts[part, j]]
        steps.append(OrderStep(part, d, graph.directions[free], _depth(product, part, mates, d)))
    return AssemblyOrder(order[0], tuple(steps))
