"""A robot's kinematic tree read from any standard URDF, and batched forward kinematics."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numba
import numpy as np

from ..errors import DualasmError, did_you_mean
from ..geometry import Array

FIXED, REVOLUTE, PRISMATIC = 0, 1, 2
_TYPES = {"fixed": FIXED, "revolute": REVOLUTE, "continuous": REVOLUTE, "prismatic": PRISMATIC}


@dataclass(frozen=True, eq=False)
class KinematicTree:
    """Links in topological order (root first) and the joint that carries each non-root link."""

    links: tuple[str, ...]
    joints: tuple[str, ...]
    """Movable (non-fixed, non-mimic) joints: the order of a full joint vector ``q``."""
    parent: np.ndarray = field(repr=False)
    """``(n_links,)`` index of each link's parent link (-1 for the root)."""
    origin: Array = field(repr=False)
    """``(n_links, 4, 4)`` joint origin in the parent link frame (identity for the root)."""
    axis: Array = field(repr=False)
    """``(n_links, 3)`` unit joint axis in the joint frame."""
    kind: np.ndarray = field(repr=False)
    """``(n_links,)`` FIXED, REVOLUTE or PRISMATIC."""
    q_index: np.ndarray = field(repr=False)
    """``(n_links,)`` index into ``q`` that drives the link's joint (-1 for fixed)."""
    q_scale: Array = field(repr=False)
    q_offset: Array = field(repr=False)
    """Mimic joints: joint value = q_scale * q[q_index] + q_offset."""
    lower: Array = field(repr=False)
    upper: Array = field(repr=False)
    velocity: Array = field(repr=False)
    """Per movable joint: limits [rad or m] and velocity limit [rad/s or m/s] (inf when absent)."""

    @classmethod
    def from_urdf(cls, path: str | Path) -> KinematicTree:
        """Read the kinematic tree of a URDF file (meshes are not loaded)."""
        from ._urdf import load_urdf

        return cls.from_yourdfpy(load_urdf(path), Path(path))

    @classmethod
    def from_yourdfpy(cls, urdf, path: Path) -> KinematicTree:
        """The tree of a URDF as yourdfpy holds it (``path``: its file, for error messages)."""
        by_child = {j.child: j for j in urdf.robot.joints}
        roots = [link.name for link in urdf.robot.links if link.name not in by_child]
        if len(roots) != 1:
            raise DualasmError(f"{path}: expected one root link, found {roots}")
        children: dict[str, list] = {}
        for j in urdf.robot.joints:
            children.setdefault(j.parent, []).append(j)
        order, stack = [], [roots[0]]
        while stack:  # depth-first, URDF order among siblings
            link = stack.pop()
            order.append(link)
            stack.extend(j.child for j in reversed(children.get(link, [])))
        joints = [by_child[link] for link in order[1:]]
        for j in joints:
            if j.type not in _TYPES:
                raise DualasmError(
                    f"{path}: joint {j.name!r} has type {j.type!r}; supported: {', '.join(_TYPES)}"
                )
        movable = [j for j in joints if j.type != "fixed" and j.mimic is None]
        names = [j.name for j in movable]
        n = len(order)
        index = {name: i for i, name in enumerate(order)}
        tree = dict(
            parent=np.full(n, -1),
            origin=np.tile(np.eye(4), (n, 1, 1)),
            axis=np.zeros((n, 3)),
            kind=np.zeros(n, dtype=np.int64),
            q_index=np.full(n, -1),
            q_scale=np.ones(n),
            q_offset=np.zeros(n),
        )
        for i, j in enumerate(joints, start=1):
            tree["parent"][i] = index[j.parent]
            if j.origin is not None:
                tree["origin"][i] = j.origin
            tree["kind"][i] = _TYPES[j.type]
            if j.type == "fixed":
                continue
            axis = np.asarray(j.axis if j.axis is not None else (1.0, 0.0, 0.0), dtype=float)
            tree["axis"][i] = axis / np.linalg.norm(axis)
            source = j.mimic.joint if j.mimic is not None else j.name
            tree["q_index"][i] = names.index(source)
            if j.mimic is not None:
                tree["q_scale"][i] = j.mimic.multiplier if j.mimic.multiplier is not None else 1.0
                tree["q_offset"][i] = j.mimic.offset if j.mimic.offset is not None else 0.0
        lim = [_limits(j) for j in movable]
        return cls(
            links=tuple(order),
            joints=tuple(names),
            **tree,
            lower=np.array([x[0] for x in lim]),
            upper=np.array([x[1] for x in lim]),
            velocity=np.array([x[2] for x in lim]),
        )

    def link_index(self, name: str) -> int:
        try:
            return self.links.index(name)
        except ValueError:
            raise DualasmError(
                f"link {name!r} is not in the URDF; {did_you_mean(name, self.links)}"
            ) from None

    def joint_index(self, name: str) -> int:
        try:
            return self.joints.index(name)
        except ValueError:
            raise DualasmError(
                f"joint {name!r} is not a movable joint of the URDF; {did_you_mean(name, self.joints)}"
            ) from None

    def fk(self, q: Array) -> Array:
        """World poses of every link ``(n, n_links, 4, 4)`` for full joint vectors ``q (n, n_joints)``."""
        q = np.ascontiguousarray(np.atleast_2d(q), dtype=np.float64)
        if q.shape[1] != len(self.joints):
            raise DualasmError(
                f"fk: q has {q.shape[1]} columns; expected {len(self.joints)} ({', '.join(self.joints)})"
            )
        out = np.empty((q.shape[0], len(self.links), 4, 4))
        _fk_kernel(
            q, self.parent, self.origin, self.axis, self.kind, self.q_index, self.q_scale, self.q_offset, out
        )
        return out

    def fk_numpy(self, q: Array) -> Array:
        """:meth:`fk` in numpy, batched over the configurations, one link at a time: the same
        poses (to rounding), with no compiled kernel to load (about 0.2 s on a command's first
        call). For the judges (`check`, `verify`), which call it a few times."""
        q = np.atleast_2d(np.asarray(q, dtype=np.float64))
        if q.shape[1] != len(self.joints):
            raise DualasmError(
                f"fk: q has {q.shape[1]} columns; expected {len(self.joints)} ({', '.join(self.joints)})"
            )
        n = q.shape[0]
        out = np.empty((n, len(self.links), 4, 4))
        out[:, 0] = self.origin[0]
        for i in range(1, len(self.links)):
            local = np.broadcast_to(self.origin[i], (n, 4, 4)).copy()
            if self.kind[i] != FIXED:
                v = self.q_scale[i] * q[:, self.q_index[i]] + self.q_offset[i]
                if self.kind[i] == REVOLUTE:
                    local[:, :3, :3] = self.origin[i, :3, :3] @ _rotations(self.axis[i], v)
                else:
                    local[:, :3, 3] += v[:, None] * (self.origin[i, :3, :3] @ self.axis[i])
            out[:, i] = out[:, self.parent[i]] @ local
        return out


def _rotations(axis: Array, angle: Array) -> Array:
    """``(n, 3, 3)`` turns by ``angle (n,)`` about the unit ``axis`` (Rodrigues)."""
    K = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    s, c = np.sin(angle)[:, None, None], np.cos(angle)[:, None, None]
    return np.eye(3) + s * K + (1.0 - c) * (K @ K)


def _limits(j) -> tuple[float, float, float]:
    if j.type == "continuous" or j.limit is None:
        lo, hi = -np.inf, np.inf
    else:
        lo, hi = float(j.limit.lower or 0.0), float(j.limit.upper or 0.0)
    vel = float(j.limit.velocity) if j.limit is not None and j.limit.velocity else np.inf
    return lo, hi, vel


@numba.njit(cache=True, inline="always")
def copy_pose(src, out):  # pragma: no cover
    """out = src for 4x4 arrays, element by element (a slice assignment in a compiled function
    costs seconds of compilation)."""
    for r in range(4):
        for c in range(4):
            out[r, c] = src[r, c]


@numba.njit(cache=True, inline="always")
def joint_local(origin, axis, kind, v, local):  # pragma: no cover
    """local = origin · motion(v): a turn about ``axis`` (revolute), a shift along it
    (prismatic) or nothing (fixed)."""
    copy_pose(origin, local)
    if kind == 0:
        return
    ax, ay, az = axis[0], axis[1], axis[2]
    if kind == 1:  # Rodrigues
        c, s = np.cos(v), np.sin(v)
        t = 1.0 - c
        m00, m01, m02 = t * ax * ax + c, t * ax * ay - s * az, t * ax * az + s * ay
        m10, m11, m12 = t * ax * ay + s * az, t * ay * ay + c, t * ay * az - s * ax
        m20, m21, m22 = t * ax * az - s * ay, t * ay * az + s * ax, t * az * az + c
        for r in range(3):
            o0, o1, o2 = origin[r, 0], origin[r, 1], origin[r, 2]
            local[r, 0] = o0 * m00 + o1 * m10 + o2 * m20
            local[r, 1] = o0 * m01 + o1 * m11 + o2 * m21
            local[r, 2] = o0 * m02 + o1 * m12 + o2 * m22
    else:
        for r in range(3):
            local[r, 3] += v * (origin[r, 0] * ax + origin[r, 1] * ay + origin[r, 2] * az)


@numba.njit(cache=True, inline="always")
def compose(A, B, out):  # pragma: no cover
    """out = A @ B for rigid 4x4 transforms (the last row is taken as 0 0 0 1)."""
    for r in range(3):
        a0, a1, a2, a3 = A[r, 0], A[r, 1], A[r, 2], A[r, 3]
        for c in range(4):
            out[r, c] = a0 * B[0, c] + a1 * B[1, c] + a2 * B[2, c]
        out[r, 3] += a3
    out[3, 0] = 0.0
    out[3, 1] = 0.0
    out[3, 2] = 0.0
    out[3, 3] = 1.0


@numba.njit(parallel=True, fastmath=False, cache=True)
def _fk_kernel(q, parent, origin, axis, kind, q_index, q_scale, q_offset, out):  # pragma: no cover  # noqa: PLR0913, PLR0917
    n, n_links = q.shape[0], parent.shape[0]
    for b in numba.prange(n):
        copy_pose(origin[0], out[b, 0])
        local = np.empty((4, 4))
        for i in range(1, n_links):
            v = q_scale[i] * q[b, q_index[i]] + q_offset[i] if kind[i] != 0 else 0.0
            joint_local(origin[i], axis[i], kind[i], v, local)
            compose(out[b, parent[i]], local, out[b, i])
