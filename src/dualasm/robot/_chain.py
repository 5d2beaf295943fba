"""One arm's kinematic chain, root to flange, and its pose and Jacobian for given joint values."""

from __future__ import annotations

from dataclasses import dataclass, field

import numba
import numpy as np

from ..geometry import Array
from ._kinematics import compose, copy_pose, joint_local
from ._robot import Robot


@dataclass(frozen=True, eq=False)
class ArmChain:
    """The links from the root to an arm's flange. Joints on the path that are not the arm's
    (the waist, say) keep the value they have in a given full configuration."""

    side: str
    columns: np.ndarray = field(repr=False)
    """``(dof,)`` the arm's joints' columns in the robot's planned vector."""
    origin: Array = field(repr=False)
    axis: Array = field(repr=False)
    kind: np.ndarray = field(repr=False)
    full_col: np.ndarray = field(repr=False)
    """``(n_chain,)`` column of the link's joint in the URDF's full vector (-1 for fixed)."""
    var: np.ndarray = field(repr=False)
    """``(n_chain,)`` index into the arm's joints for the link's joint (-1 if not an arm joint)."""
    T_flange_tcp: Array = field(repr=False)
    lower: Array = field(repr=False)
    upper: Array = field(repr=False)

    @classmethod
    def from_robot(cls, robot: Robot, side: str) -> ArmChain:
        tree = robot.tree
        path = [robot.flange_index[side]]
        while tree.parent[path[-1]] >= 0:
            path.append(int(tree.parent[path[-1]]))
        path = np.array(path[::-1][1:])  # the root's pose is the world origin
        columns = robot.arm_columns[side]
        arm_full = robot.to_full[columns]
        qi = tree.q_index[path]
        var = np.array([int(np.flatnonzero(arm_full == c)[0]) if c in arm_full else -1 for c in qi])
        if tree.q_scale[path][var >= 0].tolist() != [1.0] * int((var >= 0).sum()):
            raise ValueError("mimic joints inside an arm chain are not supported")
        return cls(
            side=side,
            columns=columns,
            origin=tree.origin[path].copy(),
            axis=tree.axis[path].copy(),
            kind=tree.kind[path].copy(),
            full_col=qi.copy(),
            var=var,
            T_flange_tcp=robot.arm(side).T_flange_tcp,
            lower=robot.lower[columns],
            upper=robot.upper[columns],
        )

    @property
    def dof(self) -> int:
        return len(self.columns)


@numba.njit(cache=True)
def chain_tcp_jacobian(  # noqa: PLR0913, PLR0917
    qa, qfull, origin, axis, kind, full_col, var, T_flange_tcp, T, J, work
):  # pragma: no cover
    """TCP pose ``T (4, 4)`` and world-frame geometric Jacobian ``J (6, dof)`` (rows: linear, angular)
    of a chain at arm values ``qa`` (other joints from ``qfull``); ``work`` is ``(3, 4, 4)`` scratch."""
    dof = qa.shape[0]
    W, local, tmp = work[0], work[1], work[2]
    for r in range(4):  # the identity, element by element (see copy_pose)
        for c in range(4):
            W[r, c] = 1.0 if r == c else 0.0
    for i in range(origin.shape[0]):
        v = 0.0
        if kind[i] != 0:
            v = qa[var[i]] if var[i] >= 0 else qfull[full_col[i]]
        joint_local(origin[i], axis[i], kind[i], v, local)
        compose(W, local, tmp)
        copy_pose(tmp, W)
        k = var[i]
        if k >= 0:  # column k: the joint axis in the world frame (position filled in below)
            ax, ay, az = axis[i, 0], axis[i, 1], axis[i, 2]
            for r in range(3):
                J[3 + r, k] = W[r, 0] * ax + W[r, 1] * ay + W[r, 2] * az
                J[r, k] = W[r, 3]  # the joint's position, for now
            if kind[i] == 2:
                J[0, k] = np.nan  # marks a prismatic column
    compose(W, T_flange_tcp, T)
    for k in range(dof):
        zx, zy, zz = J[3, k], J[4, k], J[5, k]
        if np.isnan(J[0, k]):
            J[0, k], J[1, k], J[2, k] = zx, zy, zz
            J[3, k], J[4, k], J[5, k] = 0.0, 0.0, 0.0
            continue
        rx, ry, rz = T[0, 3] - J[0, k], T[1, 3] - J[1, k], T[2, 3] - J[2, k]
        J[0, k] = zy * rz - zz * ry
        J[1, k] = zz * rx - zx * rz
        J[2, k] = zx * ry - zy * rx
