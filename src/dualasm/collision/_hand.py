"""Hand collision detection, vectorised: a parallel gripper (palm and two finger boxes) at
many TCP poses against convex pieces, in one compiled call. The test is separating axes over
the face normals of both solids: when one separates them they are apart; when none does they
are called colliding (edge-edge separations are not searched), so it never calls a colliding
hand free."""

from __future__ import annotations

from collections.abc import Sequence

import numba
import numpy as np
import trimesh

from ..geometry import Array
from ..geometry.tolerances import CONTACT, OPEN_MARGIN
from ..robot import GripperConfig
from ..threads import run_chunked
from ._world import halfspaces


def gripper_boxes(gripper: GripperConfig, width: Array, open_margin: float = OPEN_MARGIN) -> Array:
    """Palm and finger boxes in the TCP frame for jaw widths ``(n,)`` [m] -> centres and half
    extents ``(n, 3, 2, 3)`` (box, [centre, half], xyz). x = approach, y = closing axis."""
    width = np.asarray(width, dtype=float)
    fl, ft, fw = gripper.finger_size
    pd, py, pz = gripper.palm_size
    tip = gripper.finger_tip
    gap = width / 2 + open_margin
    out = np.zeros((len(width), 3, 2, 3))
    out[:, 0, 0] = [tip - fl - pd / 2, 0.0, 0.0]
    out[:, 0, 1] = [pd / 2, py / 2, pz / 2]
    for k, sign in ((1, 1.0), (2, -1.0)):
        out[:, k, 0, 0] = tip - fl / 2
        out[:, k, 0, 1] = sign * (gap + ft / 2)
        out[:, k, 1] = [fl / 2, ft / 2, fw / 2]
    return out


#: A thread of the hand test takes at least this many hands (a hand far from every piece costs
#: well under a microsecond).
HANDS_PER_THREAD = 512


class ConvexSet:
    """Convex pieces in one frame, packed for the kernels."""

    def __init__(self, pieces: Sequence[trimesh.Trimesh]):
        self.pieces = list(pieces)
        planes = [halfspaces(p) for p in pieces]
        verts = [np.asarray(p.vertices, dtype=float) for p in pieces]
        self.planes = np.concatenate(planes) if planes else np.zeros((0, 4))
        self.plane_start = np.concatenate([[0], np.cumsum([len(p) for p in planes])]).astype(np.int64)
        self.vertices = np.concatenate(verts) if verts else np.zeros((0, 3))
        self.vertex_start = np.concatenate([[0], np.cumsum([len(v) for v in verts])]).astype(np.int64)
        if not verts:
            self.centre, self.radius = np.zeros((0, 3)), np.zeros(0)
            return
        first = self.vertex_start[:-1]  # every piece at once: its box's centre, its farthest vertex
        self.centre = (
            np.minimum.reduceat(self.vertices, first, axis=0)
            + np.maximum.reduceat(self.vertices, first, axis=0)
        ) / 2
        piece = np.repeat(np.arange(len(verts)), np.diff(self.vertex_start))
        self.radius = np.maximum.reduceat(np.linalg.norm(self.vertices - self.centre[piece], axis=1), first)

    def __len__(self) -> int:
        return len(self.centre)


def hands_free(
    gripper: GripperConfig,
    T_frame_tcp: Array,
    width: Array,
    obstacles: ConvexSet,
    T_world_frame: Array | None = None,
    open_margin: float = OPEN_MARGIN,
) -> np.ndarray:
    """Which hands are free of the obstacles. ``T_frame_tcp (g, 4, 4)`` and ``width (g,)`` are
    grasps in some frame (a part's); ``T_world_frame (m, 4, 4)`` places that frame (default:
    identity) while the obstacles stay in the world. Returns ``(m, g) bool``."""
    T_frame_tcp = np.ascontiguousarray(T_frame_tcp, dtype=float).reshape(-1, 4, 4)
    poses = (
        np.eye(4)[None] if T_world_frame is None else np.asarray(T_world_frame, dtype=float).reshape(-1, 4, 4)
    )
    boxes = gripper_boxes(gripper, np.broadcast_to(width, len(T_frame_tcp)), open_margin)
    out = np.ones((len(poses), len(T_frame_tcp)), dtype=np.bool_)
    if len(obstacles):
        run_chunked(
            _hands_kernel,
            out.size,
            np.ascontiguousarray(poses),
            T_frame_tcp,
            boxes,
            obstacles.planes,
            obstacles.plane_start,
            obstacles.vertices,
            obstacles.vertex_start,
            obstacles.centre,
            obstacles.radius,
            out,
            least=HANDS_PER_THREAD,
        )
    return out


@numba.njit(nogil=True, cache=True)
def _hands_kernel(  # noqa: PLR0912, PLR0913, PLR0917
    poses,
    grasps,
    boxes,
    planes,
    plane_start,
    vertices,
    vertex_start,
    centre,
    radius,  # pragma: no cover
    out,
    start,
    stop,
):
    g, K = grasps.shape[0], centre.shape[0]
    T = np.empty((4, 4))  # T_world_tcp, made once per chunk
    for flat in range(start, stop):
        i, j = flat // g, flat % g
        for r in range(4):
            for c in range(4):
                T[r, c] = (
                    poses[i, r, 0] * grasps[j, 0, c]
                    + poses[i, r, 1] * grasps[j, 1, c]
                    + poses[i, r, 2] * grasps[j, 2, c]
                    + poses[i, r, 3] * grasps[j, 3, c]
                )
        free = True
        for b in range(3):
            h0, h1, h2 = boxes[j, b, 1, 0], boxes[j, b, 1, 1], boxes[j, b, 1, 2]
            lc0, lc1, lc2 = boxes[j, b, 0, 0], boxes[j, b, 0, 1], boxes[j, b, 0, 2]
            cx = T[0, 0] * lc0 + T[0, 1] * lc1 + T[0, 2] * lc2 + T[0, 3]
            cy = T[1, 0] * lc0 + T[1, 1] * lc1 + T[1, 2] * lc2 + T[1, 3]
            cz = T[2, 0] * lc0 + T[2, 1] * lc1 + T[2, 2] * lc2 + T[2, 3]
            reach = np.sqrt(h0 * h0 + h1 * h1 + h2 * h2)
            for k in range(K):
                dx, dy, dz = cx - centre[k, 0], cy - centre[k, 1], cz - centre[k, 2]
                rr = reach + radius[k]
                if dx * dx + dy * dy + dz * dz >= rr * rr:
                    continue
                separated = False
                for p in range(plane_start[k], plane_start[k + 1]):  # the piece's faces
                    nx, ny, nz = planes[p, 0], planes[p, 1], planes[p, 2]
                    extent = (
                        h0 * abs(nx * T[0, 0] + ny * T[1, 0] + nz * T[2, 0])
                        + h1 * abs(nx * T[0, 1] + ny * T[1, 1] + nz * T[2, 1])
                        + h2 * abs(nx * T[0, 2] + ny * T[1, 2] + nz * T[2, 2])
                    )
                    if nx * cx + ny * cy + nz * cz - planes[p, 3] - extent > CONTACT:
                        separated = True
                        break
                if not separated:  # the box's faces
                    for a in range(3):
                        ax, ay, az = T[0, a], T[1, a], T[2, a]
                        half = h0 if a == 0 else (h1 if a == 1 else h2)
                        lo, hi = np.inf, -np.inf
                        for v in range(vertex_start[k], vertex_start[k + 1]):
                            s = (
                                (vertices[v, 0] - cx) * ax
                                + (vertices[v, 1] - cy) * ay
                                + (vertices[v, 2] - cz) * az
                            )
                            lo = min(lo, s)
                            hi = max(hi, s)
                        if lo > half + CONTACT or hi < -half - CONTACT:
                            separated = True
                            break
                if not separated:
                    free = False
                    break
            if not free:
                break
        out[i, j] = free
