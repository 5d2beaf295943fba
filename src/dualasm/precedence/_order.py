"""An assembly order from the blocking graph: a disassembly search (a part may leave when it
touches the parts still there and some direction frees it from all of them; the smallest such
part goes first, so the largest tends to stay to the end as the base), reversed; each added
part's removal direction is the free axis of the product's frame farthest from every blocked
direction (CAD frames follow the product's axes), else the middle of its free cone. Orders
onto one base are ranked by how well gravity can keep every placed part seated."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..errors import DualasmError
from ..geometry import Array, directions
from ..task import Seated
from ._blocking import SEAT_SLACK_M, BlockingGraph
from ._product import Product
from ._seating import GRAVITY_SPHERE, seating_margin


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
    gravity_margin_deg: float = float("nan")
    """See :func:`gravity_margin` (set by :func:`assembly_orders`)."""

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


def depth_into(product: Product, part: int, before: list[int], d: Array) -> float:
    """How far ``part`` reaches into the parts ``before`` along ``d``: the overlap of their
    extents projected on ``d`` [m]."""
    own = product.meshes[part].vertices @ d
    theirs = np.concatenate([product.meshes[j].vertices @ d for j in before])
    return float(max(theirs.max() - own.min(), 0.0))


#: Disassembly sequences looked at per product before ranking (a count, not a clock).
MAX_ORDERS_EXPLORED = 500


def default_base(product: Product, graph: BlockingGraph) -> int:
    """The part with the most contacts, then the largest."""
    volume = np.array([m.volume for m in product.meshes])
    degree = graph.contacts.sum(axis=1)
    return int(np.lexsort((-volume, -degree))[0])


def assembly_orders(
    product: Product,
    graph: BlockingGraph,
    *,
    base: int | None = None,
    threshold_deg: float = 90.0,
    limit: int = 5,
    cones: bool = False,
) -> list[AssemblyOrder]:
    """Up to ``limit`` orders onto ``base`` (default: :func:`default_base`) in which every part
    can be added to the ones before it along a straight line, best first: the largest gravity
    margin over every prefix (see :func:`gravity_margin`; with ``cones``, over every free
    direction of the loose parts), then the disassembly search's own order (smallest parts out
    first). At most :data:`MAX_ORDERS_EXPLORED` are looked at."""
    n = len(product)
    if base is None:
        base = default_base(product, graph)
    volume = np.array([m.volume for m in product.meshes])
    found: list[list[int]] = []

    def search(present: list[int], removed: list[int]) -> None:
        if len(found) >= MAX_ORDERS_EXPLORED:
            return
        if present == [base]:
            found.append([base, *reversed(removed)])
            return
        movable = [  # free to leave the rest, and touching it (so it was held in place)
            i
            for i in present
            if i != base
            and graph.free(i, present).any()
            and graph.contacts[i, [j for j in present if j != i]].any()
        ]
        for i in sorted(movable, key=lambda k: (volume[k], k)):
            search([j for j in present if j != i], [*removed, i])

    search(list(range(n)), [])
    if not found:
        stuck = [product.names[i] for i in range(n) if not graph.free(i, list(range(n))).any()]
        raise DualasmError(
            f"no part order assembles this product onto {product.names[base]} by straight moves "
            f"(in the finished product, {', '.join(stuck) or 'every part'} cannot move at all)"
        )
    orders = [_with_removals(product, graph, order) for order in found]
    gravity = directions(GRAVITY_SPHERE)
    margins = [gravity_margin(o, gravity, threshold_deg, graph if cones else None) for o in orders]
    ranked = sorted(range(len(orders)), key=lambda k: -margins[k])  # stable: search order breaks ties
    return [dataclasses.replace(orders[k], gravity_margin_deg=margins[k]) for k in ranked[:limit]]


def gravity_margin(
    order: AssemblyOrder, gravity: Array, threshold_deg: float, cones: BlockingGraph | None = None
) -> float:
    """How far [deg] the hardest prefix of ``order`` keeps its removal directions past the
    gravity threshold, for the best of the unit ``gravity`` directions ``(g, 3)``: for every
    step, the largest over ``gravity`` of the smallest angle between it and a placed part's
    removal direction, less the threshold; the smallest over steps. Negative: some prefix has
    no orientation that keeps every placed part seated. With the blocking graph as ``cones``,
    every free direction of every loose placed part counts (see :func:`seating_margin`)."""
    if cones is not None:
        parts = order.parts

        def loose(k: int, present: int) -> list[Seated]:  # the parts of the first k steps still free
            return [
                Seated(str(s.part), cones.directions[free], threshold_deg)
                for s in order.steps[:k]
                if (free := cones.loose(s.part, parts[: present + 1], SEAT_SLACK_M)).any()
            ]

        # while step k's part goes on, the parts it will lock in are loose still
        return min(
            seating_margin(loose(k, k) + loose(k - 1, k - 1), gravity) for k in range(1, len(order.steps) + 1)
        )
    removals = np.array([s.removal for s in order.steps])  # (k, 3)
    angle = np.degrees(np.arccos(np.clip(gravity @ removals.T, -1.0, 1.0)))  # (g, k)
    worst_so_far = np.minimum.accumulate(angle, axis=1)  # each prefix's nearest removal
    return float((worst_so_far.max(axis=0) - threshold_deg).min())


def order_step(product: Product, graph: BlockingGraph, part: int, before: list[int]) -> OrderStep:
    """``part`` going on after the parts ``before``: its free directions, its removal
    (:func:`removal_direction`) and how deep it reaches into its mates along it (into all of
    ``before`` when it touches none); ``ValueError`` when it has no free direction."""
    free = graph.free(part, before)
    d = removal_direction(graph.directions, free)
    mates = [j for j in before if graph.contacts[part, j]] or before
    return OrderStep(part, d, graph.directions[free], depth_into(product, part, mates, d))


def _with_removals(product: Product, graph: BlockingGraph, order: list[int]) -> AssemblyOrder:
    steps = tuple(order_step(product, graph, order[k], order[:k]) for k in range(1, len(order)))
    return AssemblyOrder(order[0], steps)
