"""The directional blocking graph of a product: for every ordered pair of parts and every
candidate direction, whether the first part, translated along that direction from its assembled
pose until it is past the second, runs into it. Touching is allowed, interpenetration is not.

Two tests, the cheap one first. Locally, where the parts touch: a direction with a positive
component along the outward normal of a face of the moving part within :data:`CONTACT_M` of
the other is blocked (vectorised over every direction and contact face). Globally, for what is
left: the moving part, inset by :data:`TOUCH_M` (its surface moved inwards along the vertex
normals), is advanced against the other part's exact mesh (coal BVH), each advance the distance
coal measures and at least :data:`MIN_ADVANCE_M`, for at most :data:`ADVANCES` steps (most sweeps
end there: the parts meet at once, or the way is wide open); the rest of the way is one test of
the volume it sweeps (:mod:`._sweep`), halved down to :data:`MIN_ADVANCE_M` when it meets the
other, so that a part sliding along faces near it costs a few queries, not one per half
millimetre. Part ``j`` moving
along ``-d`` meets ``i`` exactly when ``i`` moving along ``d`` meets ``j``, so each unordered
pair is swept once (the candidate directions come in antipodal pairs)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import coal  # pyright: ignore[reportMissingImports]  # compiled, found via a .pth
import numpy as np
import trimesh

from ..cache import cache_dir, content_key, save_arrays
from ..geometry import Array, directions
from ..parts import interference
from ._pool import Sweep, processes_free, travels
from ._product import Product
from ._sweep import Swept, bvh, sweep_meets

#: The moving part is inset by this much, so faces in contact slide past each other [m].
TOUCH_M = 2e-4
#: Parts closer than this are in contact [m] (the Fabrica dataset's own tolerance, 2 mm).
CONTACT_M = 2e-3
#: The smallest advance of a sweep's first steps [m]: a wall thinner than this can be stepped over
#: there (the swept volume that follows sees every wall).
MIN_ADVANCE_M = 5e-4
#: Steps of conservative advancement before the rest of a sweep is tested as one swept volume.
ADVANCES = 6
#: Travel is measured to :data:`MIN_ADVANCE_M` this far [m]; beyond, only that a part runs into
#: another farther on (more than a seat's slack: :data:`SEAT_SLACK_M`).
TRAVEL_EXACT_M = 1e-2
#: Contact faces' normals are binned to these directions (642, about 8° apart): one candidate per bin.
NORMAL_BINS = "icosphere3"
#: At most this many contact normals (the largest contact areas) become candidates per part.
MAX_CONTACT_NORMALS = 12
#: Faces this close to another part (touching it, not near it), facing it, block motion towards it
#: locally [m].
LOCAL_M = 5e-5
#: A face faces another part when the way to its nearest point is within about 45° of the normal.
FACING_COS = 0.7
#: A direction whose component along a contact face's outward normal exceeds this is blocked there.
LOCAL_COS = 0.1


def _at(offset: Array):
    T = coal.Transform3s()
    T.setTranslation(np.asarray(offset, dtype=float))
    return T


class _Meshes:
    """Every part as coal sees it: exact, and inset (the moving copy)."""

    def __init__(self, meshes: Sequence[trimesh.Trimesh]):
        self.meshes = meshes
        self.exact = [bvh(m.vertices, m.faces) for m in meshes]
        self._insets: dict[tuple[int, float], object] = {}
        self._swept: dict[tuple[int, float], Swept] = {}
        self.bounds = np.array([m.bounds for m in meshes])  # (n, 2, 3)
        self._identity = coal.Transform3s()

    def inset(self, part: int, by: float = TOUCH_M):
        """``part`` with its surface moved ``by`` [m] inwards along its vertex normals (made once)."""
        key = (part, round(by, 9))
        if key not in self._insets:
            m = self.meshes[part]
            self._insets[key] = bvh(m.vertices - by * m.vertex_normals, m.faces)
        return self._insets[key]

    def swept(self, part: int, inset: float = 0.0) -> Swept:
        """``part`` inset by ``inset`` [m] (0: exact), to be swept (made once)."""
        key = (part, round(inset, 9))
        if key not in self._swept:
            m = self.meshes[part]
            v = np.asarray(m.vertices) - inset * m.vertex_normals if inset else np.asarray(m.vertices)
            self._swept[key] = Swept(v, np.asarray(m.faces, dtype=np.int64))
        return self._swept[key]

    def distance(self, moving: int, offset: Array, still: int, inset: float = TOUCH_M) -> float:
        """Distance [m] from the ``moving`` part, inset by ``inset`` [m] and moved by ``offset``, to
        ``still`` (0 or less: they interpenetrate)."""
        req, res = coal.DistanceRequest(), coal.DistanceResult()
        moved = self.inset(moving, inset)
        return float(coal.distance(moved, _at(offset), self.exact[still], self._identity, req, res))

    def exact_distance(self, a: int, b: int) -> float:
        req, res = coal.DistanceRequest(), coal.DistanceResult()
        return float(coal.distance(self.exact[a], self._identity, self.exact[b], self._identity, req, res))


def contacts(product: Product, meshes: _Meshes | None = None, tolerance: float = CONTACT_M) -> np.ndarray:
    """``(n, n) bool``: parts within ``tolerance`` [m] of each other in the assembled product."""
    meshes = meshes or _Meshes(product.meshes)
    n = len(product)
    out = np.zeros((n, n), dtype=bool)
    b = meshes.bounds
    for i in range(n):
        for j in range(i + 1, n):
            apart = np.any(b[i, 0] > b[j, 1] + tolerance) or np.any(b[j, 0] > b[i, 1] + tolerance)
            out[i, j] = out[j, i] = not apart and meshes.exact_distance(i, j) <= tolerance
    return out


def contact_faces(
    product: Product,
    i: int,
    j: int,
    tolerance: float = CONTACT_M,
    facing: bool = False,
    *,
    memo: dict | None = None,
) -> np.ndarray:
    """``(f,) bool``: faces of part ``i`` whose centres lie within ``tolerance`` [m] of part ``j``;
    with ``facing``, only those that face ``j`` there (the nearest point of ``j`` lies along the
    face's outward normal, or on the face itself). ``memo`` keeps the nearest points found for
    each pair (within :data:`CONTACT_M`), for other tolerances up to that."""
    key = (i, j)
    if memo is None or key not in memo:
        found = _nearest(product, i, j, max(tolerance, CONTACT_M))
        if memo is not None:
            memo[key] = found
    else:
        found = memo[key]
    mesh = product.meshes[i]
    near, closest, dist = found
    out = np.zeros(len(mesh.faces), dtype=bool)
    ok = dist <= tolerance
    if facing:
        along = np.einsum("ij,ij->i", closest - mesh.triangles_center[near], mesh.face_normals[near])
        ok &= (dist < 1e-5) | (along >= FACING_COS * dist)
    out[near] = ok
    return out


def _nearest(product: Product, i: int, j: int, tolerance: float) -> tuple[np.ndarray, Array, Array]:
    """The faces of part ``i`` whose centres lie within ``tolerance`` [m] of part ``j``'s box, the
    nearest point of ``j`` to each centre and its distance [m]."""
    centres = product.meshes[i].triangles_center
    b = product.meshes[j].bounds
    near = np.flatnonzero(np.all((centres >= b[0] - tolerance) & (centres <= b[1] + tolerance), axis=1))
    if not len(near):
        return near, np.zeros((0, 3)), np.zeros(0)
    closest, dist, _ = trimesh.proximity.closest_point(product.meshes[j], centres[near])
    return near, closest, dist


def contact_normals(product: Product, i: int, faces: np.ndarray) -> Array:
    """Outward normals ``(k, 3)`` of part ``i``'s contact ``faces`` (a mask): each face's normal
    binned to the nearest of :data:`NORMAL_BINS`' directions, the bins with the largest contact
    area first (at most :data:`MAX_CONTACT_NORMALS`), each as its faces' area-weighted mean
    normal: directions along which the part may leave."""
    mesh = product.meshes[i]
    normals, areas = mesh.face_normals[faces], mesh.area_faces[faces]
    if len(normals) == 0:
        return np.zeros((0, 3))
    bins = directions(NORMAL_BINS)
    nearest = np.argmax(normals @ bins.T, axis=1)
    weight = np.bincount(nearest, weights=areas, minlength=len(bins))
    summed = np.zeros((len(bins), 3))
    np.add.at(summed, nearest, normals * areas[:, None])
    top = [b for b in np.argsort(-weight)[:MAX_CONTACT_NORMALS] if weight[b] > 0]
    means = summed[top]
    return means / np.linalg.norm(means, axis=1, keepdims=True)


def locally_blocked(normals: Array, dirs: Array) -> np.ndarray:
    """``(d,) bool``: directions with a component above :data:`LOCAL_COS` along any of the moving
    part's contact-face outward ``normals (f, 3)``."""
    if len(normals) == 0:
        return np.zeros(len(dirs), dtype=bool)
    return np.any(dirs @ normals.T > LOCAL_COS, axis=1)


def candidate_directions(extra: Array | None = None, sphere: str = "icosphere2") -> Array:
    """Unit directions ``(d, 3)``, closed under negation: ±x, ±y, ±z, then ``±extra`` (e.g.
    contact normals), then the vertices of ``sphere``; duplicates (within 1e-6) dropped."""
    extra = np.zeros((0, 3)) if extra is None else np.asarray(extra, dtype=float).reshape(-1, 3)
    every = np.vstack([np.eye(3), -np.eye(3), extra, -extra, directions(sphere)])
    every /= np.linalg.norm(every, axis=1, keepdims=True)
    same = np.linalg.norm(every[:, None] - every[None], axis=2) <= 1e-6
    first = ~np.any(np.tril(same, k=-1), axis=1)  # no earlier copy
    return every[first]


def antipodes(dirs: Array) -> np.ndarray:
    """``(d,) int``: the index of each direction's negation in ``dirs``."""
    k = np.argmin(np.linalg.norm(dirs[:, None] + dirs[None], axis=2), axis=1)
    if not np.allclose(dirs[k], -dirs, atol=1e-6):
        raise ValueError("directions are not closed under negation")
    return k


def _clear_lengths(bounds_moving: Array, bounds_still: Array, dirs: Array) -> Array:
    """``(d,)`` how far [m] the moving box must go along each of ``dirs (d, 3)`` to be wholly past
    the still one."""
    corners = lambda b: np.array(np.meshgrid(*b.T)).reshape(3, -1).T  # noqa: E731
    return (
        (corners(bounds_still) @ dirs.T).max(axis=0)
        - (corners(bounds_moving) @ dirs.T).min(axis=0)
        + MIN_ADVANCE_M
    )


def _swept_boxes_meet(bm: Array, bs: Array, dirs: Array, lengths: Array) -> np.ndarray:
    """``(d,) bool``: whether the moving box ``bm (2, 3)`` swept along each of ``dirs`` for its
    ``lengths`` meets box ``bs`` (slab test per axis, all directions at once)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        s0, s1 = (bs[0] - bm[1]) / dirs, (bs[1] - bm[0]) / dirs  # (d, 3)
    still = np.abs(dirs) < 1e-12
    overlap = (bm[1] >= bs[0]) & (bm[0] <= bs[1])  # (3,): the boxes overlap on that axis at rest
    lo = np.where(still, -np.inf, np.minimum(s0, s1))
    hi = np.where(still, np.inf, np.maximum(s0, s1))
    lo = np.maximum(lo.max(axis=1), 0.0)
    hi = np.minimum(hi.min(axis=1), lengths)
    return (lo <= hi) & np.all(~still | overlap, axis=1) & (lengths > 0)


def sweep_blocked(meshes: _Meshes, moving: int, still: int, d: Array) -> bool:
    """Whether ``moving`` runs into ``still`` when translated along unit ``d`` past it."""
    bm, bs = meshes.bounds[moving], meshes.bounds[still]
    length = float(_clear_lengths(bm, bs, d[None])[0])
    if not _swept_boxes_meet(bm, bs, d[None], np.array([length]))[0]:
        return False
    return _swept_into(meshes, moving, still, d, length)


def _swept_into(
    meshes: _Meshes, moving: int, still: int, d: Array, length: float, inset: float = TOUCH_M
) -> bool:
    """Whether the ``moving`` part, inset by ``inset`` [m], runs into ``still`` on its way
    ``length`` [m] along ``d`` (:func:`_travel`)."""
    return bool(np.isfinite(_travel(meshes, moving, still, d, length, inset)))


def _travel(
    meshes: _Meshes, moving: int, still: int, d: Array, length: float, inset: float = TOUCH_M
) -> float:
    """How far [m] the ``moving`` part, inset by ``inset`` [m], goes along ``d`` before it runs
    into ``still`` (to :data:`MIN_ADVANCE_M` within :data:`TRAVEL_EXACT_M`; beyond it, at most
    ``length``; ``inf``: it does not within ``length``)."""
    s = clear = 0.0
    for _ in range(ADVANCES):  # a positive distance between the surfaces: no face crosses another
        if s > length:
            return float("inf")
        gap = meshes.distance(moving, s * d, still, inset)
        if gap <= 0.0:
            return s
        clear = s
        s += max(gap, MIN_ADVANCE_M)
    if s > length:
        return float("inf")
    part, model = meshes.swept(moving, inset), meshes.inset(moving, inset)
    other, other_model = meshes.swept(still), meshes.exact[still]

    def meets(lo: float, hi: float, at_end: bool = True) -> bool:
        return sweep_meets(part, model, other, other_model, d, lo, hi, at_end=at_end)

    if not meets(clear, length, at_end=False):  # past ``still`` at ``length``
        return float("inf")
    if clear >= TRAVEL_EXACT_M or not meets(clear, TRAVEL_EXACT_M):
        return length  # it runs into ``still`` farther on
    lo, hi = clear, TRAVEL_EXACT_M  # clear at lo, meets it by hi
    while hi - lo > MIN_ADVANCE_M:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if meets(lo, mid) else (mid, hi)
    return hi


@dataclass(frozen=True, eq=False)
class BlockingGraph:
    """Which part blocks which, along which direction, in the assembled product."""

    names: tuple[str, ...]
    directions: Array
    """``(d, 3)`` candidate directions, the product's frame."""
    blocks: np.ndarray
    """``(n, n, d) bool``: ``blocks[i, j, k]``: part ``i`` moving along ``directions[k]`` runs into ``j``."""
    contacts: np.ndarray
    """``(n, n) bool``: parts in contact."""
    travel: np.ndarray | None = None
    """``(n, n, d)``: how far [m] part ``i`` moves along ``directions[k]`` before it runs into
    ``j`` (``inf``: never; 0: at once), to :data:`MIN_ADVANCE_M` up to :data:`TRAVEL_EXACT_M`; a
    value beyond that only says it runs into ``j`` farther on."""

    def free(self, part: int, present: list[int] | np.ndarray) -> np.ndarray:
        """``(d,) bool``: directions along which ``part`` leaves the parts ``present``."""
        others = [j for j in present if j != part]
        if not others:
            return np.ones(len(self.directions), dtype=bool)
        return ~np.any(self.blocks[part, others], axis=0)

    def loose(self, part: int, present: list[int] | np.ndarray, slack: float) -> np.ndarray:
        """``(d,) bool``: directions along which ``part`` moves more than ``slack`` [m] before it
        touches a part ``present`` (free to leave, or to drop into a gap: either way not held);
        without travel distances, :meth:`free`."""
        if slack >= TRAVEL_EXACT_M:
            raise ValueError(f"slack {slack} m: travel is measured only within {TRAVEL_EXACT_M} m")
        others = [j for j in present if j != part]
        if self.travel is None or not others:
            return self.free(part, present)
        return ~np.any(self.travel[part, others] <= slack, axis=0)

    def reordered(self, order: list[int], names: list[str] | tuple[str, ...]) -> BlockingGraph:
        """The same graph over the parts ``order`` (indices of this one's), called ``names``."""
        return BlockingGraph(
            tuple(names),
            self.directions,
            self.blocks[np.ix_(order, order)],
            self.contacts[np.ix_(order, order)],
            None if self.travel is None else self.travel[np.ix_(order, order)],
        )


#: A placed part that can move farther than this [m] along a direction (short of the replay's
#: 5 mm tolerance) is loose along it: free to leave, or to drop into a gap before it meets a part
#: (a pin flush with the bottom of a through-hole whose head is far above it).
SEAT_SLACK_M = 3e-3

#: Bumped when the blocking test or its settings change (cached graphs are then recomputed).
GRAPH_VERSION = 5  # 3: pairs that interfere swept past their depth; 4: travel distances; 5: swept volumes


def blocking_graph(
    product: Product, sphere: str = "icosphere2", *, use_cache: bool = True, processes: int | None = 1
) -> BlockingGraph:
    """The directional blocking graph of ``product`` over ±axes, every part's contact normals and
    the vertices of ``sphere`` (see :func:`candidate_directions`); computed once per product
    (its meshes' content), ``sphere`` and settings, then read from the cache folder. Its sweeps
    run in ``processes`` processes (``None``: as many as the cores other tasks leave free); the
    graph is the same with any number."""
    path = _graph_file(product, sphere)
    if use_cache and path.is_file():
        with np.load(path, allow_pickle=False) as data:
            return BlockingGraph(
                product.names, data["directions"], data["blocks"], data["contacts"], data["travel"]
            )
    graph = _compute(product, sphere, processes_free() if processes is None else processes)
    if use_cache:
        _save(path, graph)
    return graph


def keep_graph(product: Product, graph: BlockingGraph, sphere: str = "icosphere2") -> None:
    """Keep ``graph`` in the cache folder as ``product``'s (the same parts, in its order and
    frame), unless one is kept already: ``dualasm init`` keeps the graph it made for the task
    it writes, so that planning the task finds it."""
    path = _graph_file(product, sphere)
    if not path.is_file() and graph.travel is not None:
        _save(path, graph)


def _graph_file(product: Product, sphere: str) -> Path:
    settings = f"{sphere} {TOUCH_M} {CONTACT_M} {MIN_ADVANCE_M} {LOCAL_M} {LOCAL_COS} v{GRAPH_VERSION}"
    key = content_key(
        settings, *(a for m in product.meshes for a in (np.asarray(m.vertices), np.asarray(m.faces)))
    )
    return cache_dir() / f"blocking-{key}.npz"


def _save(path: Path, graph: BlockingGraph) -> None:
    save_arrays(
        path,
        {
            "directions": graph.directions,
            "blocks": graph.blocks,
            "contacts": graph.contacts,
            "travel": np.asarray(graph.travel),  # made by _compute, never None
        },
    )


def _inset_for(product: Product, i: int, j: int) -> float:
    """How far [m] part ``i`` is inset to be swept past ``j``: :data:`TOUCH_M`, or that beyond
    the depth the two interfere to in the CAD (a press fit, tessellation: contact)."""
    found = interference(product.meshes[i], product.meshes[j])
    return TOUCH_M if found is None or found.depth <= TOUCH_M / 2 else found.depth + TOUCH_M


def _compute(product: Product, sphere: str, processes: int) -> BlockingGraph:
    meshes = _Meshes(product.meshes)
    touching = contacts(product, meshes)
    n = len(product)
    normals = []  # candidates: the normals of every part's faces near another part
    memo: dict = {}
    for i in range(n):
        near = [contact_faces(product, i, int(j), memo=memo) for j in np.flatnonzero(touching[i])]
        normals.append(contact_normals(product, i, np.any(near, axis=0)) if near else np.zeros((0, 3)))
    dirs = candidate_directions(np.vstack([*normals, np.zeros((0, 3))]), sphere)
    anti = antipodes(dirs)
    travel = np.full((n, n, len(dirs)), np.inf)
    sweeps: list[Sweep] = []
    at: list[tuple[int, int, int]] = []
    for i in range(n):
        for j in range(i + 1, n):
            local = np.zeros(len(dirs), dtype=bool)
            if touching[i, j]:  # i moving along d runs into j; or j moving along -d runs into i
                faces = lambda a, b: contact_faces(product, a, b, LOCAL_M, True, memo=memo)  # noqa: E731
                own = product.meshes[i].face_normals[faces(i, j)]
                theirs = product.meshes[j].face_normals[faces(j, i)]
                local = locally_blocked(own, dirs) | locally_blocked(theirs, -dirs)
            bm, bs = meshes.bounds[i], meshes.bounds[j]
            lengths = _clear_lengths(bm, bs, dirs)
            travel[i, j, local] = 0.0
            inset = _inset_for(product, i, j) if touching[i, j] else TOUCH_M
            for k in np.flatnonzero(~local & _swept_boxes_meet(bm, bs, dirs, lengths)):
                sweeps.append((i, j, dirs[k], float(lengths[k]), inset))
                at.append((i, j, int(k)))
    found = travels(product.meshes, sweeps, _sweep_chunk, _Meshes, processes)
    for (i, j, k), value in zip(at, found, strict=True):
        travel[i, j, k] = value
    for i in range(n):
        for j in range(i + 1, n):
            travel[j, i] = travel[i, j, anti]
    return BlockingGraph(product.names, dirs, np.isfinite(travel), touching, travel)


def _sweep_chunk(meshes: _Meshes, sweeps: list[Sweep]) -> list[float]:
    return [_travel(meshes, i, j, d, length, inset) for i, j, d, length, inset in sweeps]
