"""The gravity constraint on a sub-assembly held by one hand, as a function of that arm's
joints: its margins, their Jacobian, and a projection of joint samples onto the feasible set
(for thresholds like 175 deg that leave a thin cone, where rejection sampling fails)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from ..geometry import Array
from ..robot import ArmChain, Robot, chain_tcp_jacobian
from ._constraint import GRAVITY


class HeldGravity:
    """Margins ``h_j(q) = cos(threshold_j) - (R_world_asm(q) d_j) · g``: part j stays seated
    while h_j > 0 (its removal direction is more than threshold_j from gravity)."""

    def __init__(
        self,
        robot: Robot,
        side: str,
        T_tcp_asm: Array,
        removals: ArrayLike,
        thresholds_deg: ArrayLike,
        q_base: Array | None = None,
        parts: Sequence[str] = (),
    ):
        """``removals (m, 3)`` (assembly frame) and ``thresholds_deg (m,)``: one row per free
        direction; ``parts``: the part each row keeps seated (for what the bundle records)."""
        self.robot, self.side = robot, side
        self.parts = tuple(parts)
        self.chain = ArmChain.from_robot(robot, side)
        self.R_tcp_asm = np.asarray(T_tcp_asm, dtype=float)[:3, :3]
        self.removals = np.asarray(removals, dtype=float).reshape(-1, 3)
        self.cos = np.cos(np.radians(np.asarray(thresholds_deg, dtype=float).reshape(-1)))
        self.q_base = robot.home if q_base is None else np.asarray(q_base, dtype=float)
        self._full = robot.full_q(self.q_base)[0]

    def full(self, qa: Array) -> Array:
        """Arm configurations ``(n, dof_arm)`` -> planned configurations ``(n, robot.dof)``."""
        q = np.tile(self.q_base, (len(qa), 1))
        q[:, self.chain.columns] = qa
        return q

    def margins(self, qa: Array) -> Array:
        """``(n, m)`` h_j for arm configurations ``(n, dof_arm)``."""
        qa = np.atleast_2d(qa)
        R = self.robot.tcp(self.full(qa), self.side)[:, :3, :3] @ self.R_tcp_asm
        w = np.einsum("nij,mj->nmi", R, self.removals)
        return self.cos[None] - w @ GRAVITY

    def ok(self, qa: Array) -> np.ndarray:
        return np.all(self.margins(qa) > 0.0, axis=1)

    def jacobian(self, qa: Array) -> tuple[Array, Array]:
        """Margins ``(m,)`` and their Jacobian ``(m, dof_arm)`` at one arm configuration: a
        revolute joint with world axis a turns w_j at a × w_j, so dh_j/dq = -g · (a × w_j)."""
        qa = np.asarray(qa, dtype=float)
        T, J = np.empty((4, 4)), np.empty((6, len(qa)))
        c = self.chain
        chain_tcp_jacobian(
            qa,
            self._full,
            c.origin,
            c.axis,
            c.kind,
            c.full_col,
            c.var,
            c.T_flange_tcp,
            T,
            J,
            np.empty((3, 4, 4)),
        )
        w = (T[:3, :3] @ self.R_tcp_asm) @ self.removals.T  # (3, m)
        dw = np.cross(J[3:].T[:, None, :], w.T[None, :, :])  # (dof, m, 3)
        return self.cos - w.T @ GRAVITY, -(dw @ GRAVITY).T

    def project(self, qa: Array, target: float = 0.02, iterations: int = 20) -> Array | None:
        """Move an arm configuration onto h_j >= ``target`` for all j (Gauss-Newton on the
        violated margins, within the joint limits); None if it does not get there. The target
        is capped at half the largest margin a constraint allows (1 + cos(threshold)), so a
        thin cone is aimed at its middle."""
        q = np.asarray(qa, dtype=float).copy()
        goal = np.minimum(target, 0.5 * (1.0 + self.cos))
        lo, hi = self.chain.lower, self.chain.upper
        for _ in range(iterations):
            h, J = self.jacobian(q)
            low = h < goal
            if not low.any():
                return q
            Jl = J[low]
            dq = Jl.T @ np.linalg.solve(Jl @ Jl.T + 1e-12 * np.eye(int(low.sum())), 1.05 * goal[low] - h[low])
            step = np.abs(dq).max()
            if step > 0.5:
                dq *= 0.5 / step
            q = np.clip(q + dq, lo, hi)
        return q if np.all(self.jacobian(q)[0] > 0.0) else None
