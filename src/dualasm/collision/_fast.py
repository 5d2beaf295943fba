"""The fast checker, conservative by construction: a configuration it calls free is free for
the exact geometry (given its margin). Links and carried parts are covered by spheres; links
with convex geometry (boxes, cylinders) and carried parts are also kept as convex pieces, and
obstacles are convex pieces. A pair is free when one side's spheres clear the other's pieces,
or else when their pieces are separated by a face normal; pairs without pieces are checked
sphere against sphere. Every configuration of a batch is checked in one compiled call, with a
bounding-sphere broad phase per link."""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence

import numba
import numpy as np

from ..geometry._se3 import Array
from ..geometry.tolerances import CONTACT
from ..robot import Robot
from ._hand import ConvexSet
from ._model import SphereModel
from ._spheres import cover_with_spheres
from ._world import Attachment, Obstacle


def hand_links(robot: Robot, side: str) -> set[int]:
    """The flange link and every link below it (palm, fingers)."""
    tree = robot.tree
    out = {robot.flange_index[side]}
    for i in range(len(tree.links)):  # parents come before children
        if int(tree.parent[i]) in out:
            out.add(i)
    return out


def gripper_links(robot: Robot, side: str) -> set[int]:
    """The links below the flange (palm, fingers)."""
    return hand_links(robot, side) - {robot.flange_index[side]}


def interpolate(qa: Array, qb: Array, resolution: float) -> Array:
    """States from ``qa`` to ``qb`` inclusive, successive ones at most ``resolution`` apart."""
    qa, qb = np.asarray(qa, dtype=float), np.asarray(qb, dtype=float)
    steps = max(1, int(np.ceil(np.max(np.abs(qb - qa)) / resolution)))
    t = np.linspace(0.0, 1.0, steps + 1)[:, None]
    return qa + t * (qb - qa)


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
        n_links = len(robot.links)
        # a carried part is a virtual link n_links + i, posed at its hand's flange
        self.loads, self.obstacles = list(attached), list(obstacles)
        self._flange = np.array([robot.flange_index[a.side] for a in attached], dtype=np.int64)
        self._T_flange_load = np.array(
            [robot.arm(a.side).T_flange_tcp @ a.T_tcp_part for a in attached]
        ).reshape(-1, 4, 4)
        link, centre, radius = [model.link], [model.centre], [model.radius]
        piece_link, piece_meshes = [], []
        for i, a in enumerate(attached):
            c, r = _load_spheres(a.part.mesh)
            link.append(np.full(len(r), n_links + i))
            centre.append(c)
            radius.append(r)
            piece_link += [n_links + i] * len(a.part.pieces)
            piece_meshes += list(a.part.pieces)
        link = np.concatenate(link)
        order = np.argsort(link, kind="stable")
        self.link, self.centre, self.radius = (
            link[order],
            np.concatenate(centre)[order],
            np.concatenate(radius)[order],
        )
        keys, first = np.unique(self.link, return_index=True)
        self.group_start = np.append(first, len(order)).astype(np.int64)
        self.group_link = self.link[first]
        self.group_centre, self.group_radius = _bounding_spheres(self.centre, self.radius, self.group_start)
        self._pieces, self._piece_range = _piece_table(
            model, piece_link, piece_meshes, n_links + len(attached)
        )
        self.sphere_pairs, self.one_way, self.two_way = self._pairs(
            {int(k): g for g, k in enumerate(keys)}, n_links
        )
        self.group_world = ~np.isin(self.group_link, sorted(self.skip))
        self._world(obstacles)

    def _pairs(self, group_of: dict[int, int], n_links: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """What to check: enabled link pairs, each carried part against every robot link but
        its own hand and against the other hand's parts. Returns sphere-sphere group pairs,
        (group, link) pairs checked against the link's pieces, and (group a, link a, group b,
        link b) pairs where both sides have pieces: free if either a's spheres clear b's pieces
        or b's spheres clear a's."""
        has_pieces = self._piece_range[1:] > self._piece_range[:-1]
        spheres, one_way, two_way = [], [], []

        def add(a: int, b: int) -> None:
            if a not in group_of or b not in group_of:
                return
            if has_pieces[a] and has_pieces[b]:
                two_way.append((group_of[a], a, group_of[b], b))
            elif has_pieces[b]:
                one_way.append((group_of[a], b))
            elif has_pieces[a]:
                one_way.append((group_of[b], a))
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
        return (
            np.array(spheres, dtype=np.int64).reshape(-1, 2),
            np.array(one_way, dtype=np.int64).reshape(-1, 2),
            np.array(two_way, dtype=np.int64).reshape(-1, 4),
        )

    def _world(self, obstacles: Sequence[Obstacle]) -> None:
        self.world = ConvexSet([piece for o in obstacles for piece in o.pieces])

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
        Ts = self.robot.fk(q, {**self.opening, **(opening or {})})
        if self.loads:
            if T_tcp_load is None:
                T_flange_load = self._T_flange_load
            else:
                T_flange_tcp = np.array([self.robot.arm(a.side).T_flange_tcp for a in self.loads])
                T_flange_load = T_flange_tcp[None] @ np.asarray(T_tcp_load, dtype=float).reshape(
                    len(Ts), -1, 4, 4
                )
            Ts = np.concatenate([Ts, Ts[:, self._flange] @ T_flange_load], axis=1)
        planes, start, centre, radius, order, verts, vstart = self._pieces
        w = self.world
        out = np.empty(len(Ts), dtype=np.bool_)
        _free_kernel(
            Ts,
            self.link,
            self.centre,
            self.radius,
            self.group_start,
            self.group_link,
            self.group_centre,
            self.group_radius,
            self.sphere_pairs,
            self.one_way,
            self.two_way,
            self._piece_range,
            order,
            planes,
            start,
            centre,
            radius,
            w.planes,
            w.plane_start,
            w.centre,
            w.radius,
            self.group_world,
            verts,
            vstart,
            w.vertices,
            w.vertex_start,
            self.margin,
            out,
        )
        return out

    def valid(
        self, q: Array, T_tcp_load: Array | None = None, opening: Mapping[str, Array] | None = None
    ) -> np.ndarray:
        """``(n,) bool``: within the joint limits and collision free (see :meth:`collision_free`)."""
        q = np.atleast_2d(np.asarray(q, dtype=float))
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


_LOAD_SPHERES: dict[int, tuple] = {}


def _load_spheres(mesh) -> tuple[Array, Array]:
    """Spheres of a carried part, fitted once per mesh (the planner builds many checkers)."""
    hit = _LOAD_SPHERES.get(id(mesh))
    if hit is None or hit[0] is not mesh:
        hit = (mesh, *cover_with_spheres(mesh))
        _LOAD_SPHERES[id(mesh)] = hit
    return hit[1], hit[2]


def _piece_table(model: SphereModel, load_link: list[int], load_pieces: list, n_links: int):
    """The robot's link pieces plus the carried parts' pieces (virtual links), sorted by link."""
    p, loads = model.pieces, ConvexSet(load_pieces)
    planes = np.concatenate([p.planes, loads.planes])
    start = np.concatenate([p.start, p.start[-1] + loads.plane_start[1:]])
    centre = np.vstack([p.centre.reshape(-1, 3), loads.centre])
    radius = np.concatenate([p.radius, loads.radius])
    verts = np.concatenate([p.vertices, loads.vertices])
    vstart = np.concatenate([p.vstart, p.vstart[-1] + loads.vertex_start[1:]])
    link = np.concatenate([p.link, np.asarray(load_link, dtype=np.int64)])
    order = np.argsort(link, kind="stable")
    piece_range = np.searchsorted(link[order], np.arange(n_links + 1)).astype(np.int64)
    return (planes, start, centre, radius, order, verts, vstart), piece_range


def _bounding_spheres(centre: Array, radius: Array, start: np.ndarray) -> tuple[Array, Array]:
    centres, radii = [], []
    for a, b in itertools.pairwise(start):
        lo = (centre[a:b] - radius[a:b, None]).min(axis=0)
        hi = (centre[a:b] + radius[a:b, None]).max(axis=0)
        c = (lo + hi) / 2
        centres.append(c)
        radii.append(np.max(np.linalg.norm(centre[a:b] - c, axis=1) + radius[a:b]))
    return np.array(centres), np.array(radii)


@numba.njit(cache=True, inline="always")
def _apart(a, i, b, j, reach):  # pragma: no cover
    dx, dy, dz = a[i, 0] - b[j, 0], a[i, 1] - b[j, 1], a[i, 2] - b[j, 2]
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


@numba.njit(cache=True)
def _clear_of_link(
    T,
    W,
    GW,
    g,
    group_start,
    group_radius,
    radius,
    lo,
    hi,
    order,
    planes,
    start,
    centre,  # pragma: no cover
    piece_radius,
    margin,
):
    """Do group g's spheres (world centres W) clear every convex piece of a link at pose T?"""
    PC = np.empty((1, 3))
    for kk in range(lo, hi):
        k = order[kk]
        _to_world(T, centre[k], PC, 0)
        if _apart(GW, g, PC, 0, group_radius[g] + piece_radius[k] + margin):
            continue
        for s in range(group_start[g], group_start[g + 1]):
            if _apart(W, s, PC, 0, radius[s] + piece_radius[k] + margin):
                continue
            dx, dy, dz = W[s, 0] - T[0, 3], W[s, 1] - T[1, 3], W[s, 2] - T[2, 3]
            x = T[0, 0] * dx + T[1, 0] * dy + T[2, 0] * dz  # into the link frame
            y = T[0, 1] * dx + T[1, 1] * dy + T[2, 1] * dz
            z = T[0, 2] * dx + T[1, 2] * dy + T[2, 2] * dz
            if _separation(planes, start[k], start[k + 1], x, y, z) < radius[s] + margin:
                return False
    return True


@numba.njit(cache=True)
def _piece_in_world(T, k, planes, start, verts, vstart):  # pragma: no cover
    """Vertices ``(v, 3)`` and planes ``(h, 4)`` of piece k at pose T, in the world."""
    nv, nh = vstart[k + 1] - vstart[k], start[k + 1] - start[k]
    V, P = np.empty((nv, 3)), np.empty((nh, 4))
    for i in range(nv):
        _to_world(T, verts[vstart[k] + i], V, i)
    for i in range(nh):
        h = start[k] + i
        for r in range(3):
            P[i, r] = T[r, 0] * planes[h, 0] + T[r, 1] * planes[h, 1] + T[r, 2] * planes[h, 2]
        P[i, 3] = planes[h, 3] + P[i, 0] * T[0, 3] + P[i, 1] * T[1, 3] + P[i, 2] * T[2, 3]
    return V, P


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
def _pieces_apart(
    Ta,
    a_lo,
    a_hi,
    a_order,
    Tb,
    b_lo,
    b_hi,
    b_order,
    planes,
    start,
    centre,
    radius,
    verts,  # pragma: no cover
    vstart,
    b_planes,
    b_start,
    b_centre,
    b_radius,
    b_verts,
    b_vstart,
    margin,
):
    """Are all convex pieces of set a (at Ta) clear of all of set b (at Tb)? Separating axes over
    both pieces' face normals, by more than ``margin``; none found counts as touching."""
    CA, CB = np.empty((1, 3)), np.empty((1, 3))
    for ia in range(a_lo, a_hi):
        ka = a_order[ia]
        _to_world(Ta, centre[ka], CA, 0)
        Va, Pa = _piece_in_world(Ta, ka, planes, start, verts, vstart)
        for ib in range(b_lo, b_hi):
            kb = b_order[ib]
            _to_world(Tb, b_centre[kb], CB, 0)
            if _apart(CA, 0, CB, 0, radius[ka] + b_radius[kb] + margin):
                continue
            Vb, Pb = _piece_in_world(Tb, kb, b_planes, b_start, b_verts, b_vstart)
            if not (_separated(Pb, Va, margin) or _separated(Pa, Vb, margin)):
                return False
    return True


@numba.njit(parallel=True, cache=True)
def _free_kernel(
    Ts,
    link,
    centre,
    radius,
    group_start,
    group_link,
    group_centre,
    group_radius,  # pragma: no cover
    sphere_pairs,
    one_way,
    two_way,
    piece_range,
    order,
    planes,
    start,
    piece_centre,
    piece_radius,
    world_planes,
    world_start,
    world_centre,
    world_radius,
    group_world,
    verts,
    vstart,
    world_verts,
    world_vstart,
    margin,
    out,
):
    n, S, G = Ts.shape[0], link.shape[0], group_link.shape[0]
    identity = np.eye(4)
    world_order = np.arange(world_centre.shape[0])
    for b in numba.prange(n):
        W = np.empty((S, 3))
        for s in range(S):
            _to_world(Ts[b, link[s]], centre[s], W, s)
        GW = np.empty((G, 3))
        for g in range(G):
            _to_world(Ts[b, group_link[g]], group_centre[g], GW, g)
        free = True
        for p in range(sphere_pairs.shape[0]):
            ga, gb = sphere_pairs[p, 0], sphere_pairs[p, 1]
            if _apart(GW, ga, GW, gb, group_radius[ga] + group_radius[gb] + margin):
                continue
            for i in range(group_start[ga], group_start[ga + 1]):
                for j in range(group_start[gb], group_start[gb + 1]):
                    if not _apart(W, i, W, j, radius[i] + radius[j] + margin):
                        free = False
                        break
                if not free:
                    break
            if not free:
                break
        for p in range(one_way.shape[0] if free else 0):
            g, L = one_way[p, 0], one_way[p, 1]
            if not _clear_of_link(
                Ts[b, L],
                W,
                GW,
                g,
                group_start,
                group_radius,
                radius,
                piece_range[L],
                piece_range[L + 1],
                order,
                planes,
                start,
                piece_centre,
                piece_radius,
                margin,
            ):
                free = False
                break
        for p in range(two_way.shape[0] if free else 0):
            ga, La, gb, Lb = two_way[p, 0], two_way[p, 1], two_way[p, 2], two_way[p, 3]
            if _clear_of_link(
                Ts[b, Lb],
                W,
                GW,
                ga,
                group_start,
                group_radius,
                radius,
                piece_range[Lb],
                piece_range[Lb + 1],
                order,
                planes,
                start,
                piece_centre,
                piece_radius,
                margin,
            ):
                continue
            if not _clear_of_link(
                Ts[b, La],
                W,
                GW,
                gb,
                group_start,
                group_radius,
                radius,
                piece_range[La],
                piece_range[La + 1],
                order,
                planes,
                start,
                piece_centre,
                piece_radius,
                margin,
            ) and not _pieces_apart(
                Ts[b, La],
                piece_range[La],
                piece_range[La + 1],
                order,
                Ts[b, Lb],
                piece_range[Lb],
                piece_range[Lb + 1],
                order,
                planes,
                start,
                piece_centre,
                piece_radius,
                verts,
                vstart,
                planes,
                start,
                piece_centre,
                piece_radius,
                verts,
                vstart,
                margin,
            ):  # neither side's spheres clear the other's pieces: the pieces against each other
                free = False
                break
        for g in range(G if free else 0):  # the world: pieces at rest, an identity "link"
            if not group_world[g]:
                continue
            if not _clear_of_link(
                identity,
                W,
                GW,
                g,
                group_start,
                group_radius,
                radius,
                0,
                world_centre.shape[0],
                world_order,
                world_planes,
                world_start,
                world_centre,
                world_radius,
                margin,
            ):
                L = group_link[g]  # the spheres touch: the link's own convex pieces may still clear
                if piece_range[L + 1] == piece_range[L] or not _pieces_apart(
                    Ts[b, L],
                    piece_range[L],
                    piece_range[L + 1],
                    order,
                    identity,
                    0,
                    world_centre.shape[0],
                    world_order,
                    planes,
                    start,
                    piece_centre,
                    piece_radius,
                    verts,
                    vstart,
                    world_planes,
                    world_start,
                    world_centre,
                    world_radius,
                    world_verts,
                    world_vstart,
                    margin,
                ):
                    free = False
                    break
        out[b] = free
