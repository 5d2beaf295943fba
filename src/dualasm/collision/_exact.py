"""The exact reference: the same queries as the fast checker, answered by coal on the URDF's
collision geometry (primitives as primitives, meshes as BVH) and the parts' convex pieces.
Slow (a loop per configuration); used by tests, benchmarks and bundle checks."""

from __future__ import annotations

from collections.abc import Iterator, Sequence

import coal  # pyright: ignore[reportMissingImports]  # compiled, found via a .pth
import numpy as np

from ..geometry import Array
from ..robot import ARMS, Robot
from ._fast import hand_links
from ._geometry import LinkShape, link_shapes
from ._model import SphereModel
from ._world import Attachment, Obstacle


def _coal_shape(shape: LinkShape):
    if shape.kind == "box":
        return coal.Box(*shape.size)
    if shape.kind == "cylinder":
        return coal.Cylinder(*shape.size)
    if shape.kind == "sphere":
        return coal.Sphere(shape.size[0])
    return _bvh(shape.mesh)


def _bvh(mesh):
    model = coal.BVHModelOBBRSS()
    model.beginModel(len(mesh.faces), len(mesh.vertices))
    model.addVertices(np.asarray(mesh.vertices, dtype=float))
    model.addTriangles(np.asarray(mesh.faces, dtype=np.int64))
    model.endModel()
    return model


def _convex(piece):
    points = coal.StdVec_Vec3s()
    for v in np.asarray(piece.vertices, dtype=float):
        points.append(v)
    return coal.Convex.convexHull(points, False, None)


def _transform(T: Array) -> coal.Transform3s:
    return coal.Transform3s(np.ascontiguousarray(T[:3, :3]), np.ascontiguousarray(T[:3, 3]))


class ExactChecker:
    """Collision queries with coal, over the same link pairs as the fast checker.

    With ``surfaces=True`` the parts are their meshes (coal BVH) rather than their convex
    pieces: exact for imported parts, whose pieces only approximate them. ``opening``: jaw
    openings [m] per arm (default: the config's)."""

    def __init__(
        self,
        robot: Robot,
        model: SphereModel,
        obstacles: Sequence[Obstacle] = (),
        attached: Sequence[Attachment] = (),
        *,
        surfaces: bool = False,
        opening: dict[str, float] | None = None,
    ):
        self.robot, self.opening = robot, dict(opening or {})
        self.shapes = [
            (robot.tree.link_index(s.link), s.T_link_shape, _coal_shape(s)) for s in link_shapes(robot.config)
        ]
        self.link_pairs = model.link_pairs()
        identity = _transform(np.eye(4))
        self.world = []
        for o in obstacles:
            if surfaces and o.mesh is not None:
                self.world.append((o.name, _bvh(o.mesh), identity))
            else:
                self.world += [(o.name, _convex(p), identity) for p in o.pieces]
        self.attached = []
        for a in attached:
            T = robot.arm(a.side).T_flange_tcp @ a.T_tcp_part
            shapes = [_bvh(a.part.mesh)] if surfaces else [_convex(p) for p in a.part.pieces]
            self.attached += [(a.side, a.label, robot.flange_index[a.side], T, g) for g in shapes]
        self._hands = {side: hand_links(robot, side) for side in ARMS}
        names = robot.links
        self._names = [names[i] for i in range(len(names))]
        for side in ARMS:
            for i in self._hands[side]:
                self._names[i] = f"{side} hand"

    def collision_free(self, q: Array) -> np.ndarray:
        """``(n,) bool`` by coal, one configuration at a time."""
        Ts = self.robot.fk(q, self.opening)
        return np.array([self.first_contact(T) is None for T in Ts])

    def first_contact(
        self, Ts: Array, allow: frozenset[frozenset[str]] = frozenset()
    ) -> tuple[str, str] | None:
        """The first pair in contact at link poses ``Ts (n_links, 4, 4)``, by name (a link, ``"left
        hand"``/``"right hand"`` for a hand's links, an obstacle or a carried part), or ``None``.
        Pairs in ``allow`` (sets of two names) may touch. A hand never collides with what it carries."""
        request, result = coal.CollisionRequest(), coal.CollisionResult()
        for na, g1, t1, nb, g2, t2 in self._candidates(Ts):
            if frozenset((na, nb)) in allow:
                continue
            result.clear()
            if coal.collide(g1, t1, g2, t2, request, result) > 0:
                return na, nb
        return None

    def _candidates(self, Ts: Array) -> Iterator[tuple]:
        """Every pair that may collide, as ``(name, geometry, transform)`` twice: link-link,
        link-obstacle, carried part-obstacle, carried part-link (not its own hand's) and carried
        part-carried part (across the hands), in that order."""
        placed = [(link, _transform(Ts[link] @ T), g) for link, T, g in self.shapes]
        by_link: dict[int, list] = {}
        for link, t, g in placed:
            by_link.setdefault(link, []).append((t, g))
        for a, b in self.link_pairs:
            na, nb = self._names[a], self._names[b]
            for ta, ga in by_link.get(a, []):
                for tb, gb in by_link.get(b, []):
                    yield na, ga, ta, nb, gb, tb
        for link, t, g in placed:
            for name, gw, tw in self.world:
                yield self._names[link], g, t, name, gw, tw
        carried = [(side, n, _transform(Ts[flange] @ T), g) for side, n, flange, T, g in self.attached]
        for side, n, t, g in carried:
            for name, gw, tw in self.world:
                yield n, g, t, name, gw, tw
            for link, tl, gl in placed:
                if link not in self._hands[side]:
                    yield n, g, t, self._names[link], gl, tl
            for other, n2, t2, g2 in carried:
                if other != side and side == ARMS[0]:
                    yield n, g, t, n2, g2, t2


def exact_hands_free(
    gripper, T_world_tcp: Array, width: Array, pieces, open_margin: float | None = None
) -> np.ndarray:
    """The reference of ``hands_free``: the gripper's three boxes against convex pieces, with
    coal, one hand pose at a time -> ``(n,) bool``."""
    from ..geometry.tolerances import OPEN_MARGIN
    from ._hand import gripper_boxes

    convex = [_convex(p) for p in pieces]
    identity = coal.Transform3s()
    margin = OPEN_MARGIN if open_margin is None else open_margin
    boxes = gripper_boxes(gripper, np.broadcast_to(width, len(T_world_tcp)), margin)
    free = np.ones(len(T_world_tcp), dtype=bool)
    request, result = coal.CollisionRequest(), coal.CollisionResult()
    for i, T in enumerate(T_world_tcp):
        for centre, half in boxes[i]:
            tf = coal.Transform3s(np.ascontiguousarray(T[:3, :3]), T[:3, :3] @ centre + T[:3, 3])
            box = coal.Box(*(2 * half))
            for shape in convex:
                result.clear()
                if coal.collide(box, tf, shape, identity, request, result):
                    free[i] = False
                    break
            if not free[i]:
                break
    return free
