"""The fast checker, conservative by construction: a configuration it calls free is free for
the exact geometry (given its margin). Links and carried parts are covered by spheres; links
with convex geometry (boxes, cylinders) and carried parts are also kept as convex pieces, and
obstacles are convex pieces. A pair is free when one side's spheres clear the other's pieces,
or else when their pieces are separated by a face normal; pairs without pieces are checked
sphere against sphere. A batch of configurations is checked in one compiled call, a slice per
kernel thread, with a bounding-sphere broad phase per link."""

from __future__ import annotations

import copy
import functools
import weakref
from collections.abc import Mapping, Sequence
from typing import NamedTuple

import numba
import numpy as np

from ..errors import DualasmError
from ..geometry import Array
from ..geometry.tolerances import CONTACT
from ..robot import Robot
from ..threads import run_chunked
from ._hand import ConvexSet
from ._model import SphereModel
from ._world import Attachment, Obstacle

#: A thread of the collision check takes at least this many configurations (one costs
#: microseconds: a smaller batch is not worth a second thread).
FREE_PER_THREAD = 4

#: Sphere, piece and pair tables of recent sets of carried parts: (model, parts and hands,
#: skipped links) -> (weak references to the model and the parts, tables).
_LOAD_TABLES: dict = {}


@functools.lru_cache(maxsize=16)
def hand_links(robot: Robot, side: str) -> frozenset[int]:
    """The flange link and every link below it (palm, fingers); found once per robot and arm
    (every checker asks)."""
    tree = robot.tree
    out = {robot.flange_index[side]}
    for i in range(len(tree.links)):  # parents come before children
        if int(tree.parent[i]) in out:
            out.add(i)
    return frozenset(out)


def gripper_links(robot: Robot, side: str) -> frozenset[int]:
    """The links below the flange (palm, fingers)."""
    return hand_links(robot, side) - {robot.flange_index[side]}


def interpolate(qa: Array, qb: Array, resolution: float) -> Array:
    """States from ``qa`` to ``qb`` inclusive, successive ones at most ``resolution`` apart."""
    qa, qb = np.asarray(qa, dtype=float), np.asarray(qb, dtype=float)
    steps = max(1, int(np.ceil(np.max(np.abs(qb - qa)) / resolution)))
    t = np.linspace(0.0, 1.0, steps + 1)[:, None]
    return qa + t * (qb - qa)


class Spheres(NamedTuple):
    """The spheres of links and carried parts (virtual links), sorted by link, in groups of one
    link each with a bounding sphere, packed for the kernel."""

    link: np.ndarray
    """``(s,) int`` the link (or virtual link) of each sphere."""
    centre: Array
    """``(s, 3)`` [m], link frame."""
    radius: Array
    """``(s,)`` [m]"""
    group_start: np.ndarray
    """``(groups + 1,) int`` first sphere of each group."""
    group_link: np.ndarray
    """``(groups,) int``"""
    group_centre: Array
    """``(groups, 3)`` bounding sphere centre [m], link frame."""
    group_radius: Array
    """``(groups,)`` [m]"""
    group_world: np.ndarray
    """``(groups,) bool`` checked against the world."""


class Pieces(NamedTuple):
    """Convex pieces, each in the frame of its link, packed for the kernel: piece ``order[i]``
    for ``i`` in ``range[L]..range[L + 1]`` belongs to link ``L``."""

    range: np.ndarray
    order: np.ndarray
    planes: Array
    """``(h, 4)`` unit normal and offset, inside where n·x <= d."""
    start: np.ndarray
    """``(pieces + 1,) int`` first plane of each piece."""
    centre: Array
    radius: Array
    verts: Array
    vstart: np.ndarray

    @classmethod
    def of(cls, pieces: ConvexSet) -> Pieces:
        """A set of pieces at rest in one frame (the world), as one link."""
        n = len(pieces)
        return cls(
            np.array([0, n], dtype=np.int64),
            np.arange(n, dtype=np.int64),
            pieces.planes,
            pieces.plane_start,
            pieces.centre.reshape(-1, 3),
            pieces.radius,
            pieces.vertices,
            pieces.vertex_start,
        )


class Pairs(NamedTuple):
    """What to check against what."""

    spheres: np.ndarray
    """``(p, 2)`` group pairs checked sphere against sphere."""
    pieces: np.ndarray
    """``(p, 4)`` (group a, link a, group b, link b): free if a's spheres clear b's pieces; where
    a has pieces too (group b >= 0), also if b's spheres clear a's pieces, or else if the pieces
    are apart. Rows with b's group -1 (a without pieces) come first."""


class FastChecker:
    """Validity of configurations and edges of one robot in one scene."""

    def __init__(
        self,
        robot: Robot,
        model: SphereModel,
        obstacles: Sequence[Obstacle] = (),
        attached: Sequence[Attachment] = (),
        margin: float = 0.0,
        skip_links: Sequence[int] = (),
        opening: Mapping[str, float] | None = None,
    ):
        """``skip_links``: robot links left out of the checks against the world and the carried
        parts, though still checked against the robot's other links (a gripper checked by its
        own boxes near contact, say). ``opening``: jaw openings [m] per arm (default: the
        config's, fully open), also given per call."""
        self.opening = dict(opening or {})
        self.robot, self.model, self.margin = robot, model, float(margin) + CONTACT
        self.skip = {int(k) for k in skip_links}
        self.left_out: str | None = None
        self._set_loads(list(attached))
        self._set_world(list(obstacles))

    # -- the scene -----------------------------------------------------------------------------
    def _set_loads(self, attached: list[Attachment]) -> None:
        """Carried parts: a part is a virtual link ``n_links + i``, posed at its hand's flange."""
        robot = self.robot
        self.loads = attached
        self._flange = np.array([robot.flange_index[a.side] for a in attached], dtype=np.int64)
        self._T_flange_load = np.array(
            [robot.arm(a.side).T_flange_tcp @ a.T_tcp_part for a in attached]
        ).reshape(-1, 4, 4)
        # the tables depend on which parts each hand carries, not where: kept for the same parts
        key = (id(self.model), tuple((id(a.part), a.side) for a in attached), frozenset(self.skip))
        hit = _LOAD_TABLES.get(key)
        owners = (self.model, *(a.part for a in attached))  # an id is only theirs while they live
        if hit is not None and all(ref() is o for ref, o in zip(hit[0], owners, strict=True)):
            self.spheres, self.pieces, self.pairs = hit[1]
        else:
            self._build_load_tables(attached)
            if len(_LOAD_TABLES) >= 256:
                _LOAD_TABLES.pop(next(iter(_LOAD_TABLES)))
            tables = (self.spheres, self.pieces, self.pairs)
            _LOAD_TABLES[key] = (tuple(weakref.ref(o) for o in owners), tables)
        if self.left_out is not None:
            self._leave_out(self.left_out)

    def _leave_out(self, side: str) -> None:
        """Drop every test that involves the links ``side``'s joints move or a part its hand
        carries: the spheres stay (the kernel and its compiled form are the same), the pairs
        and world tests of those links go."""
        n_links = len(self.robot.links)
        gone_links = set(self.robot.arm_links[side])
        gone_links |= {n_links + i for i, a in enumerate(self.loads) if a.side == side}
        gone = np.isin(self.spheres.group_link, sorted(gone_links))
        self.spheres = self.spheres._replace(group_world=self.spheres.group_world & ~gone)
        sp, pc = self.pairs.spheres, self.pairs.pieces
        keep_s = ~(gone[sp[:, 0]] | gone[sp[:, 1]])
        keep_p = ~(np.isin(pc[:, 1], sorted(gone_links)) | np.isin(pc[:, 3], sorted(gone_links)))
        self.pairs = Pairs(sp[keep_s], pc[keep_p])

    def _build_load_tables(self, attached: list[Attachment]) -> None:
        robot, model = self.robot, self.model
        n_links = len(robot.links)
        link, centre, radius = [model.link], [model.centre], [model.radius]
        piece_link, piece_meshes = [], []
        for i, a in enumerate(attached):
            c, r = a.part.spheres
            link.append(np.full(len(r), n_links + i))
            centre.append(c)
            radius.append(r)
            piece_link += [n_links + i] * len(a.part.pieces)
            piece_meshes += list(a.part.pieces)
        link = np.concatenate(link)
        order = np.argsort(link, kind="stable")
        link, centre, radius = link[order], np.concatenate(centre)[order], np.concatenate(radius)[order]
        keys, first = np.unique(link, return_index=True)
        group_start = np.append(first, len(order)).astype(np.int64)
        group_link = link[first]
        group_centre, group_radius = _bounding_spheres(centre, radius, group_start)
        group_world = ~np.isin(group_link, sorted(self.skip))
        self.spheres = Spheres(
            link, centre, radius, group_start, group_link, group_centre, group_radius, group_world
        )
        self.pieces = _piece_table(model, piece_link, piece_meshes, n_links + len(attached))
        self.pairs = self._pairs({int(k): g for g, k in enumerate(keys)}, n_links)

    def _set_world(self, obstacles: list[Obstacle]) -> None:
        self.obstacles = obstacles
        self.world = ConvexSet([piece for o in obstacles for piece in o.pieces])
        self._world_pieces = Pieces.of(self.world)

    def with_scene(
        self,
        obstacles: Sequence[Obstacle] | None = None,
        attached: Sequence[Attachment] | None = None,
        opening: Mapping[str, float] | None = None,
    ) -> FastChecker:
        """The same robot, margin and skipped links with other obstacles, carried parts or jaw
        openings (``None`` keeps this checker's); the robot's spheres and pieces are shared."""
        out = copy.copy(self)
        if opening is not None:
            out.opening = dict(opening)
        if attached is not None:
            out._set_loads(list(attached))
        if obstacles is not None:
            out._set_world(list(obstacles))
        return out

    def without_arm(self, side: str) -> FastChecker:
        """This checker with every collision test left out that involves ``side``'s arm (the
        links its joints move, the parts its hand carries). Its tests are some of this one's, of
        bodies whose poses do not depend on ``side``'s joints: what it finds in collision, this
        one does too, whatever ``side``'s joints (the others the same). A pair of the two arms'
        configurations that either arm's half refuses is refused whole."""
        out = copy.copy(self)
        out.left_out = side
        out._leave_out(side)
        return out

    def _pairs(self, group_of: dict[int, int], n_links: int) -> Pairs:
        """What to check: enabled link pairs, each carried part against every robot link but
        its own hand and against the other hand's parts."""
        has_pieces = self.pieces.range[1:] > self.pieces.range[:-1]
        spheres, one_way, two_way = [], [], []

        def add(a: int, b: int) -> None:
            if a not in group_of or b not in group_of:
                return
            if has_pieces[a] and has_pieces[b]:
                two_way.append((group_of[a], a, group_of[b], b))
            elif has_pieces[b]:
                one_way.append((group_of[a], a, -1, b))
            elif has_pieces[a]:
                one_way.append((group_of[b], b, -1, a))
            else:
                spheres.append((group_of[a], group_of[b]))

        for a, b in self.model.link_pairs():
            add(a, b)
        robot_links = sorted(set(self.model.link.tolist()))
        for i, load in enumerate(self.loads):
            own = hand_links(self.robot, load.side)
            for other in robot_links:
                if other not in own and other not in self.skip:
                    add(n_links + i, other)
            for j in range(i + 1, len(self.loads)):
                if self.loads[j].side != load.side:
                    add(n_links + i, n_links + j)
        return Pairs(
            np.array(spheres, dtype=np.int64).reshape(-1, 2),
            np.array(one_way + two_way, dtype=np.int64).reshape(-1, 4),
        )

    # -- checks --------------------------------------------------------------------------------
    def in_limits(self, q: Array) -> np.ndarray:
        q = np.atleast_2d(q)
        return np.all((q >= self.robot.lower) & (q <= self.robot.upper), axis=1)

    def collision_free(
        self, q: Array, T_tcp_load: Array | None = None, opening: Mapping[str, Array] | None = None
    ) -> np.ndarray:
        """``(n,) bool`` for configurations ``(n, dof)``: no self, world or carried-part collision.
        ``T_tcp_load (n, n_loads, 4, 4)``, when given, holds each carried part differently in
        each configuration (one grasp pair per configuration, say); ``opening`` gives jaw
        openings [m] per arm, a number or one per configuration, over the checker's own."""
        q = _configurations(q, self.robot.dof)
        if T_tcp_load is not None:
            T_tcp_load = np.asarray(T_tcp_load, dtype=float)
            if T_tcp_load.shape != (len(q), len(self.loads), 4, 4):
                raise DualasmError(
                    f"FastChecker: T_tcp_load has shape {T_tcp_load.shape}; expected "
                    f"({len(q)}, {len(self.loads)}, 4, 4) (configurations, carried parts)"
                )
        Ts = self.robot.fk(q, {**self.opening, **(opening or {})})
        if self.loads:
            if T_tcp_load is None:
                T_flange_load = self._T_flange_load
            else:
                T_flange_tcp = np.array([self.robot.arm(a.side).T_flange_tcp for a in self.loads])
                T_flange_load = T_flange_tcp[None] @ T_tcp_load
            Ts = np.concatenate([Ts, Ts[:, self._flange] @ T_flange_load], axis=1)
        out = np.empty(len(Ts), dtype=np.bool_)
        args = (Ts, self.spheres, self.pieces, self._world_pieces, self.pairs, self.margin, out)
        if _parallel_cached():
            _free_batch(*args, max(1, min(numba.get_num_threads(), len(Ts) // FREE_PER_THREAD)))
        else:  # the first run after installing: the serial kernel on Python threads
            run_chunked(_free_kernel, len(Ts), *args, least=FREE_PER_THREAD)
        return out

    def valid(
        self, q: Array, T_tcp_load: Array | None = None, opening: Mapping[str, Array] | None = None
    ) -> np.ndarray:
        """``(n,) bool``: within the joint limits and collision free (see :meth:`collision_free`)."""
        q = _configurations(q, self.robot.dof)
        ok = self.in_limits(q)
        if ok.any():
            loads = None if T_tcp_load is None else np.asarray(T_tcp_load)[ok]
            widths = {side: np.broadcast_to(w, len(q))[ok] for side, w in (opening or {}).items()}
            ok[ok] = self.collision_free(q[ok], loads, widths)
        return ok

    def edge_valid(self, qa: Array, qb: Array, resolution: float = 0.02) -> bool:
        """Every configuration on the straight joint-space segment, at most ``resolution`` [rad]
        apart in every joint, is valid (checked in one batch)."""
        return bool(self.valid(interpolate(qa, qb, resolution)).all())


def _configurations(q: Array, dof: int) -> Array:
    """``(n, dof)`` float from one configuration or a batch; anything else is misuse."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    if q.ndim != 2 or q.shape[1] != dof:
        raise DualasmError(f"FastChecker: configurations of shape {q.shape}; expected (n, {dof})")
    return q


def _piece_table(model: SphereModel, load_link: list[int], load_pieces: list, n_links: int) -> Pieces:
    """The robot's link pieces plus the carried parts' pieces (virtual links), sorted by link."""
    p, loads = model.pieces, ConvexSet(load_pieces)
    link = np.concatenate([p.link, np.asarray(load_link, dtype=np.int64)])
    order = np.argsort(link, kind="stable")
    return Pieces(
        range=np.searchsorted(link[order], np.arange(n_links + 1)).astype(np.int64),
        order=order,
        planes=np.concatenate([p.planes, loads.planes]),
        start=np.concatenate([p.start, p.start[-1] + loads.plane_start[1:]]),
        centre=np.vstack([p.centre.reshape(-1, 3), loads.centre]),
        radius=np.concatenate([p.radius, loads.radius]),
        verts=np.concatenate([p.vertices, loads.vertices]),
        vstart=np.concatenate([p.vstart, p.vstart[-1] + loads.vertex_start[1:]]),
    )


def _bounding_spheres(centre: Array, radius: Array, start: np.ndarray) -> tuple[Array, Array]:
    """A sphere around each group of spheres ``start[g] .. start[g + 1]`` (none empty): centred
    on the box that holds them, out to the farthest."""
    first = start[:-1]
    lo = np.minimum.reduceat(centre - radius[:, None], first, axis=0)
    hi = np.maximum.reduceat(centre + radius[:, None], first, axis=0)
    c = (lo + hi) / 2
    group = np.repeat(np.arange(len(first)), np.diff(start))
    far = np.linalg.norm(centre - c[group], axis=1) + radius
    return c, np.maximum.reduceat(far, first)


@numba.njit(cache=True, inline="always")
def _apart(a, i, b, j, reach):  # pragma: no cover
    dx, dy, dz = a[i, 0] - b[j, 0], a[i, 1] - b[j, 1], a[i, 2] - b[j, 2]
    return dx * dx + dy * dy + dz * dz >= reach * reach


@numba.njit(cache=True, inline="always")
def _apart_from(a, i, x, y, z, reach):  # pragma: no cover
    dx, dy, dz = a[i, 0] - x, a[i, 1] - y, a[i, 2] - z
    return dx * dx + dy * dy + dz * dz >= reach * reach


@numba.njit(cache=True, inline="always")
def _to_world(T, c, out, k):  # pragma: no cover
    for r in range(3):
        out[k, r] = T[r, 0] * c[0] + T[r, 1] * c[1] + T[r, 2] * c[2] + T[r, 3]


@numba.njit(cache=True, inline="always")
def _separation(planes, lo, hi, x, y, z):  # pragma: no cover
    """Largest plane distance of a point: a lower bound of its distance to the convex piece."""
    sep = -np.inf
    for h in range(lo, hi):
        d = planes[h, 0] * x + planes[h, 1] * y + planes[h, 2] * z - planes[h, 3]
        sep = max(sep, d)
    return sep


@numba.njit(cache=True, inline="always")
def _clear_of_link(T, W, GW, g, S, P, lo, hi, margin):  # pragma: no cover  # noqa: PLR0913, PLR0917
    """Do group g's spheres (world centres W, group centres GW) clear every convex piece of
    ``P`` in ``lo..hi`` (a link's) at pose T?"""
    for kk in range(lo, hi):  # the piece's centre in scalars: no array made per call
        k = P.order[kk]
        c = P.centre[k]
        px = T[0, 0] * c[0] + T[0, 1] * c[1] + T[0, 2] * c[2] + T[0, 3]
        py = T[1, 0] * c[0] + T[1, 1] * c[1] + T[1, 2] * c[2] + T[1, 3]
        pz = T[2, 0] * c[0] + T[2, 1] * c[1] + T[2, 2] * c[2] + T[2, 3]
        if _apart_from(GW, g, px, py, pz, S.group_radius[g] + P.radius[k] + margin):
            continue
        for s in range(S.group_start[g], S.group_start[g + 1]):
            if _apart_from(W, s, px, py, pz, S.radius[s] + P.radius[k] + margin):
                continue
            dx, dy, dz = W[s, 0] - T[0, 3], W[s, 1] - T[1, 3], W[s, 2] - T[2, 3]
            x = T[0, 0] * dx + T[1, 0] * dy + T[2, 0] * dz  # into the link frame
            y = T[0, 1] * dx + T[1, 1] * dy + T[2, 1] * dz
            z = T[0, 2] * dx + T[1, 2] * dy + T[2, 2] * dz
            if _separation(P.planes, P.start[k], P.start[k + 1], x, y, z) < S.radius[s] + margin:
                return False
    return True


@numba.njit(cache=True)
def _piece_in_world(T, k, P):  # pragma: no cover
    """Vertices ``(v, 3)`` and planes ``(h, 4)`` of piece k of ``P`` at pose T, in the world."""
    nv, nh = P.vstart[k + 1] - P.vstart[k], P.start[k + 1] - P.start[k]
    V, H = np.empty((nv, 3)), np.empty((nh, 4))
    for i in range(nv):
        _to_world(T, P.verts[P.vstart[k] + i], V, i)
    for i in range(nh):
        h = P.start[k] + i
        for r in range(3):
            H[i, r] = T[r, 0] * P.planes[h, 0] + T[r, 1] * P.planes[h, 1] + T[r, 2] * P.planes[h, 2]
        H[i, 3] = P.planes[h, 3] + H[i, 0] * T[0, 3] + H[i, 1] * T[1, 3] + H[i, 2] * T[2, 3]
    return V, H


@numba.njit(cache=True)
def _separated(P, V, margin):  # pragma: no cover
    """Does one of the planes P leave every vertex V beyond ``margin``?"""
    for h in range(P.shape[0]):
        lo = np.inf
        for i in range(V.shape[0]):
            lo = min(lo, P[h, 0] * V[i, 0] + P[h, 1] * V[i, 1] + P[h, 2] * V[i, 2] - P[h, 3])
        if lo > margin:
            return True
    return False


@numba.njit(cache=True)
def _pieces_apart(Ta, A, a_lo, a_hi, Tb, B, b_lo, b_hi, margin):  # pragma: no cover  # noqa: PLR0913, PLR0917
    """Are the pieces ``a_lo..a_hi`` of ``A`` (at Ta) clear of the pieces ``b_lo..b_hi`` of ``B``
    (at Tb)? Separating axes over both pieces' face normals, by more than ``margin``; none
    found counts as touching."""
    CA, CB = np.empty((1, 3)), np.empty((1, 3))
    for ia in range(a_lo, a_hi):
        ka = A.order[ia]
        _to_world(Ta, A.centre[ka], CA, 0)
        Va, Ha = _piece_in_world(Ta, ka, A)
        for ib in range(b_lo, b_hi):
            kb = B.order[ib]
            _to_world(Tb, B.centre[kb], CB, 0)
            if _apart(CA, 0, CB, 0, A.radius[ka] + B.radius[kb] + margin):
                continue
            Vb, Hb = _piece_in_world(Tb, kb, B)
            if not (_separated(Hb, Va, margin) or _separated(Ha, Vb, margin)):
                return False
    return True


@numba.njit(cache=True)
def _spheres_apart(W, GW, S, ga, gb, margin):  # pragma: no cover
    """Are the spheres of groups ga and gb apart?"""
    if _apart(GW, ga, GW, gb, S.group_radius[ga] + S.group_radius[gb] + margin):
        return True
    for i in range(S.group_start[ga], S.group_start[ga + 1]):
        for j in range(S.group_start[gb], S.group_start[gb + 1]):
            if not _apart(W, i, W, j, S.radius[i] + S.radius[j] + margin):
                return False
    return True


@numba.njit(nogil=True, cache=True)  # nogil: a first run calls it on Python threads
def _free_kernel(Ts, S, P, world, pairs, margin, out, start, stop):  # pragma: no cover  # noqa: PLR0912, PLR0913, PLR0917
    """``out[b]`` for ``start <= b < stop``: configuration b (link poses ``Ts[b]``, carried parts
    as extra links) is free of self-collision (``pairs``) and of the world's pieces."""
    n_spheres, n_groups = S.link.shape[0], S.group_link.shape[0]
    identity = np.eye(4)
    w_lo, w_hi = world.range[0], world.range[1]  # not a literal 0: that would compile the callees twice
    W, GW = np.empty((n_spheres, 3)), np.empty((n_groups, 3))  # once per chunk: reused for each b
    for b in range(start, stop):
        for s in range(n_spheres):
            _to_world(Ts[b, S.link[s]], S.centre[s], W, s)
        for g in range(n_groups):
            _to_world(Ts[b, S.group_link[g]], S.group_centre[g], GW, g)
        free = True
        for p in range(pairs.spheres.shape[0]):
            if not _spheres_apart(W, GW, S, pairs.spheres[p, 0], pairs.spheres[p, 1], margin):
                free = False
                break
        for p in range(pairs.pieces.shape[0] if free else 0):
            ga, La, gb, Lb = pairs.pieces[p, 0], pairs.pieces[p, 1], pairs.pieces[p, 2], pairs.pieces[p, 3]
            clear = False
            for side in range(1 if gb < 0 else 2):  # ga's spheres against Lb's pieces, then gb's against La's
                g, L = (ga, Lb) if side == 0 else (gb, La)
                if _clear_of_link(Ts[b, L], W, GW, g, S, P, P.range[L], P.range[L + 1], margin):
                    clear = True
                    break
            if not clear and (
                gb < 0
                or not _pieces_apart(
                    Ts[b, La],
                    P,
                    P.range[La],
                    P.range[La + 1],
                    Ts[b, Lb],
                    P,
                    P.range[Lb],
                    P.range[Lb + 1],
                    margin,
                )
            ):  # no side's spheres clear the other's pieces and, where both have pieces, the pieces touch
                free = False
                break
        for g in range(n_groups if free else 0):  # the world: pieces at rest, an identity "link"
            if not S.group_world[g]:
                continue
            if not _clear_of_link(identity, W, GW, g, S, world, w_lo, w_hi, margin):
                L = S.group_link[g]  # the spheres touch: the link's own convex pieces may still clear
                lo, hi = P.range[L], P.range[L + 1]
                if hi == lo or not _pieces_apart(Ts[b, L], P, lo, hi, identity, world, w_lo, w_hi, margin):
                    free = False
                    break
        out[b] = free


@numba.njit(parallel=True, cache=True)
def _free_batch(Ts, S, P, world, pairs, margin, out, k):  # pragma: no cover
    """Every configuration of a batch: :func:`_free_kernel` over ``k`` slices, one per kernel
    thread. The parallel loop is kept to that call: numba compiles a ``parallel=True`` loop's body
    once more for its threads, and the first plan after installing waits for that (the whole
    check as the loop's body took 12.3 s to compile, the check and this loop 9.9 s). Numba's own
    threads start in microseconds, where the planner's many small batches (an edge of a path)
    would wait about 0.1 ms for a Python thread."""
    n = Ts.shape[0]
    for c in numba.prange(k):
        _free_kernel(Ts, S, P, world, pairs, margin, out, c * n // k, (c + 1) * n // k)


def _cached(kernel) -> bool:
    try:  # numba has no public query for its disk cache
        return bool(kernel._cache._cache_file._load_index())
    except Exception:  # any failure: not known to be cached
        return False


@functools.cache
def _parallel_cached() -> bool:
    """Is the parallel loop compiled already (asked once per process)? Until it is, this
    process checks on Python threads, which start slower but need no compiling; both give the
    same answers. The background compilation of the first run makes it for the runs after."""
    return _cached(_free_batch)


def kernel_cached() -> bool:
    """Has the collision kernel, both its forms, a compiled version in numba's disk cache (of
    this source)? ``False`` where that cannot be told."""
    return _cached(_free_kernel) and _cached(_free_batch)


def compile_kernels(checker: FastChecker) -> None:
    """Compile (and cache) both forms of the collision kernel with the types every plan uses
    (the serial one first: a first plan waits for it). The link poses are placeholders, not the
    robot's forward kinematics, whose own compiling would hold the kernel back."""
    Ts = np.tile(np.eye(4), (1, len(checker.robot.links), 1, 1))
    args = (Ts, checker.spheres, checker.pieces, checker._world_pieces, checker.pairs, checker.margin)
    _free_kernel(*args, np.empty(1, dtype=np.bool_), 0, 1)
    _free_batch(*args, np.empty(1, dtype=np.bool_), 1)
