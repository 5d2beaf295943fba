"""The exact reference: the same queries as the fast checker, answered by coal on the URDF's
collision geometry (primitives as primitives, meshes as BVH) and the parts' convex pieces.
Slow (a loop per configuration); used by tests, benchmarks and bundle checks."""

from __future__ import annotations

from collections.abc import Sequence

import coal
import numpy as np

from ..geometry._se3 import Array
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
    model.addSubModel(np.asarray(mesh.vertices, dtype=float), np.asarray(mesh.faces, dtype=np.int32))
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
    """Collision queries with coal, over the same link pairs as the fast checker."""

    def __init__(
        self,
        robot: Robot,
        model: SphereModel,
        obstacles: Sequence[Obstacle] = (),
        attached: Sequence[Attachment] = (),
    ):
        self.robot = robot
        self.shapes = [
            (robot.tree.link_index(s.link), s.T_link_shape, _coal_shape(s))
            for s in link_shapes(robot.config.urdf)
        ]
        self.link_pairs = model.link_pairs()
        self.world = [(_convex(p), _transform(np.eye(4))) for o in obstacles for p in o.pieces]
        self.attached = []
        for a in attached:
            T = robot.arm(a.side).T_flange_tcp @ a.T_tcp_part
            for piece in a.part.pieces:
                self.attached.append((a.side, robot.flange_index[a.side], T, _convex(piece)))
        self._hands = {side: hand_links(robot, side) for side in ARMS}

    def collision_free(self, q: Array) -> np.ndarray:
        """``(n,) bool`` by coal, one configuration at a time."""
        Ts = self.robot.fk(q)
        return np.array([self._free(T) for T in Ts])

    def _free(self, Ts: Array) -> bool:
        request, result = coal.CollisionRequest(), coal.CollisionResult()

        def hit(g1, t1, g2, t2) -> bool:
            result.clear()
            return coal.collide(g1, t1, g2, t2, request, result) > 0

        placed = [(link, _transform(Ts[link] @ T), g) for link, T, g in self.shapes]
        by_link: dict[int, list] = {}
        for link, t, g in placed:
            by_link.setdefault(link, []).append((t, g))
        for a, b in self.link_pairs:
            for ta, ga in by_link.get(a, []):
                for tb, gb in by_link.get(b, []):
                    if hit(ga, ta, gb, tb):
                        return False
        for _, t, g in placed:
            for gw, tw in self.world:
                if hit(g, t, gw, tw):
                    return False
        carried = [(side, _transform(Ts[flange] @ T), g) for side, flange, T, g in self.attached]
        for side, t, g in carried:
            for gw, tw in self.world:
                if hit(g, t, gw, tw):
                    return False
            for link, tl, gl in placed:
                if link not in self._hands[side] and hit(g, t, gl, tl):
                    return False
            for other, t2, g2 in carried:
                if other != side and side == ARMS[0] and hit(g, t, g2, t2):
                    return False
        return True


def exact_hands_free(gripper, T_world_tcp: Array, width: Array, pieces) -> np.ndarray:
    """The reference of ``hands_free``: the gripper's three boxes against convex pieces, with
    coal, one hand pose at a time -> ``(n,) bool``."""
    from ._hand import gripper_boxes

    convex = [_convex(p) for p in pieces]
    identity = coal.Transform3s()
    boxes = gripper_boxes(gripper, np.broadcast_to(width, len(T_world_tcp)))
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
