"""Batched inverse kinematics: damped least squares (Levenberg-Marquardt with error-dependent
damping) within joint limits, random restarts, all targets solved in one compiled call."""

from __future__ import annotations

from dataclasses import dataclass, field

import numba
import numpy as np

from ..config import check_fields
from ..errors import DualasmError
from ..geometry import Array, rotation_angle
from ..threads import run_chunked
from ._chain import ArmChain, chain_tcp_jacobian
from ._robot import Robot

#: Chunks per thread of a batch of targets (see :func:`~dualasm.threads.run_chunked`).
IK_CHUNKS = 8


@dataclass(frozen=True)
class IkConfig:
    pos_tol: float = 1e-3
    """Position tolerance [m]."""
    rot_tol: float = 0.01
    """Orientation tolerance [rad]."""
    max_iter: int = 30
    """Iterations per attempt."""
    restarts: int = 60
    """Random restarts after the seeded attempt fails."""
    limit_margin: float = 0.0
    """Solutions stay this far inside the joint limits [rad or m]."""
    rot_weight: float = 0.2
    """Metres of position error worth one radian of orientation error."""
    max_step: float = 0.4
    """Largest joint change per iteration [rad]."""
    null_gain: float = 0.05
    """Pull towards the seed in the null space (redundant arms)."""
    best_of: int = 1
    """Collect this many solutions and keep the one nearest the seed (continuity along paths)."""
    stall: int = 0
    """Give an attempt up when its error has not halved in this many iterations (0: never): one
    stuck at a joint limit or out of reach ends early, and the next restart begins."""

    def __post_init__(self) -> None:
        check_fields(
            self,
            positive=("pos_tol", "rot_tol", "max_iter", "rot_weight", "max_step", "best_of"),
            non_negative=("restarts", "limit_margin", "null_gain", "stall"),
        )


@dataclass(frozen=True, eq=False)
class IkResult:
    """Solutions for n targets of one arm."""

    success: np.ndarray
    """``(n,) bool``: within both tolerances (re-checked by forward kinematics)."""
    q: Array = field(repr=False)
    """``(n, robot.dof)`` full planned configurations: the seed with the arm's joints solved."""
    pos_err: Array = field(repr=False)
    """``(n,)`` [m]"""
    rot_err: Array = field(repr=False)
    """``(n,)`` [rad]"""
    attempts: np.ndarray = field(repr=False)
    """``(n,)`` attempts used (1 = solved from the seed)."""

    @property
    def rate(self) -> float:
        return float(self.success.mean()) if len(self.success) else 0.0


def solve_ik(
    robot: Robot,
    side: str,
    T_world_tcp: Array,
    *,
    rng: np.random.Generator,
    seed: Array | None = None,
    config: IkConfig = IkConfig(),
    chain: ArmChain | None = None,
) -> IkResult:
    """Solve ``T_world_tcp (n, 4, 4)`` for one arm. ``seed`` is a planned configuration ``(dof,)``
    or one per target ``(n, dof)`` (default: home); joints other than the arm's keep its values."""
    T = np.asarray(T_world_tcp, dtype=float)
    if T.shape == (4, 4):
        T = T[None]
    if T.ndim != 3 or T.shape[1:] != (4, 4):
        raise DualasmError(f"solve_ik: targets of shape {T.shape}; expected (4, 4) or (n, 4, 4) poses")
    T = np.ascontiguousarray(T)
    n = len(T)
    chain = chain or ArmChain.from_robot(robot, side)
    seed = robot.home if seed is None else np.asarray(seed, dtype=float)
    if seed.shape not in ((robot.dof,), (n, robot.dof)):
        raise DualasmError(
            f"solve_ik: seed of shape {seed.shape}; expected ({robot.dof},) or ({n}, {robot.dof})"
        )
    seeds = np.ascontiguousarray(np.broadcast_to(seed, (n, robot.dof)), dtype=float)
    lo = chain.lower + config.limit_margin
    hi = chain.upper - config.limit_margin
    if np.any(lo > hi):
        raise DualasmError(f"ik: limit_margin {config.limit_margin} leaves no range for some joint")
    qa0 = np.ascontiguousarray(np.clip(seeds[:, chain.columns], lo, hi))  # one layout: one compilation
    restarts = rng.uniform(lo, hi, size=(n, config.restarts, chain.dof))
    qa = np.empty((n, chain.dof))
    attempts = np.zeros(n, dtype=np.int64)
    arm = (chain.origin, chain.axis, chain.kind, chain.full_col, chain.var, chain.T_flange_tcp, lo, hi)
    settings = (
        float(config.pos_tol),
        float(config.rot_tol),
        int(config.max_iter),
        float(config.rot_weight),
        float(config.max_step),
        float(config.null_gain),
        int(config.best_of),
        int(config.stall),
    )
    qfull = robot.full_q(seeds)
    # targets differ in cost (restarts): each thread takes several chunks in turn
    run_chunked(_ik_kernel, n, T, qa0, qfull, restarts, arm, settings, qa, attempts, chunks=IK_CHUNKS)
    q = seeds.copy()
    q[:, chain.columns] = qa
    reached = robot.tcp(q, side)
    pos_err = np.linalg.norm(reached[:, :3, 3] - T[:, :3, 3], axis=1)
    rot_err = rotation_angle(reached[:, :3, :3], T[:, :3, :3])
    success = (pos_err <= config.pos_tol) & (rot_err <= config.rot_tol)
    return IkResult(success, q, pos_err, rot_err, attempts)


@numba.njit(cache=True)
def _error(T_target, T, w, e):  # pragma: no cover
    """Weighted world-frame pose error: position, then w * log(R_target R^T)."""
    R = np.empty((3, 3))
    for i in range(3):
        e[i] = T_target[i, 3] - T[i, 3]
        for j in range(3):
            R[i, j] = T_target[i, 0] * T[j, 0] + T_target[i, 1] * T[j, 1] + T_target[i, 2] * T[j, 2]
    c = min(1.0, max(-1.0, (R[0, 0] + R[1, 1] + R[2, 2] - 1.0) / 2.0))
    angle = np.arccos(c)
    vx, vy, vz = R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]
    if angle < 1e-6:
        k = 0.5
    elif angle > np.pi - 1e-4:  # near pi: the axis from the diagonal
        ax = np.sqrt(max(0.0, (R[0, 0] + 1.0) / 2.0))
        ay = np.sqrt(max(0.0, (R[1, 1] + 1.0) / 2.0))
        az = np.sqrt(max(0.0, (R[2, 2] + 1.0) / 2.0))
        if R[0, 1] < 0:
            ay = -ay
        if R[0, 2] < 0:
            az = -az
        e[3], e[4], e[5] = w * angle * ax, w * angle * ay, w * angle * az
        return
    else:
        k = angle / (2.0 * np.sin(angle))
    e[3], e[4], e[5] = w * k * vx, w * k * vy, w * k * vz


@numba.njit(cache=True)
def _solve_spd(A, b, x):  # pragma: no cover
    """Solve the symmetric positive definite system ``A x = b`` in place (Cholesky; A is overwritten)."""
    n = b.shape[0]
    for j in range(n):
        d = A[j, j]
        for k in range(j):
            d -= A[j, k] * A[j, k]
        d = np.sqrt(d)
        A[j, j] = d
        for i in range(j + 1, n):
            v = A[i, j]
            for k in range(j):
                v -= A[i, k] * A[j, k]
            A[i, j] = v / d
    for i in range(n):
        v = b[i]
        for k in range(i):
            v -= A[i, k] * x[k]
        x[i] = v / A[i, i]
    for i in range(n - 1, -1, -1):
        v = x[i]
        for k in range(i + 1, n):
            v -= A[k, i] * x[k]
        x[i] = v / A[i, i]


@numba.njit(cache=True)
def _dls_step(J, e, lam, A, y, dq):  # pragma: no cover
    """dq = J^T (J J^T + lam I)^-1 e."""
    dof = J.shape[1]
    for i in range(6):
        for j in range(i + 1):
            v = 0.0
            for k in range(dof):
                v += J[i, k] * J[j, k]
            A[i, j] = v
            A[j, i] = v
        A[i, i] += lam
    _solve_spd(A, e, y)
    for k in range(dof):
        v = 0.0
        for i in range(6):
            v += J[i, k] * y[i]
        dq[k] = v


@numba.njit(nogil=True, cache=True)
def _ik_kernel(  # noqa: PLR0912, PLR0913, PLR0915, PLR0917
    targets, qa0s, qfulls, restarts, arm, settings, out, attempts, start, stop
):  # pragma: no cover
    """Targets ``start <= b < stop``: each solved from its seed ``qa0s[b]`` and then its
    ``restarts[b]``; the solution (or the last iterate) goes to ``out[b]``, the attempts made to
    ``attempts[b]``. ``arm``: the chain's arrays and joint limits (as :func:`solve_ik` packs
    them); ``settings``: the :class:`IkConfig` numbers. One function, not a loop calling a
    per-target one: each level of calls is optimised again inside its caller, which the first
    plan after installing waits for."""
    origin, axis, kind, full_col, var, T_flange_tcp, lo, hi = arm
    pos_tol, rot_tol, max_iter, w, max_step, null_gain, best_of, stall = settings
    dof = qa0s.shape[1]
    T = np.empty((4, 4))  # scratch, made once per chunk
    J = np.empty((6, dof))
    work = np.empty((3, 4, 4))
    A = np.empty((6, 6))
    e, y, Jp = np.empty(6), np.empty(6), np.empty(6)
    dq, dq2, pull, q = np.empty(dof), np.empty(dof), np.empty(dof), np.empty(dof)
    best = np.empty(dof)
    for b in range(start, stop):
        target, qa0, qfull = targets[b], qa0s[b], qfulls[b]
        best_dist = np.inf
        found = 0
        used = restarts.shape[1] + 1
        for attempt in range(restarts.shape[1] + 1):
            for k in range(dof):  # element by element: slice assignments cost seconds of compilation
                q[k] = qa0[k] if attempt == 0 else restarts[b, attempt - 1, k]
            converged = False
            mark = np.inf  # the squared error at the last check for a stall
            for it in range(max_iter):
                chain_tcp_jacobian(q, qfull, origin, axis, kind, full_col, var, T_flange_tcp, T, J, work)
                _error(target, T, w, e)
                perr = np.sqrt(e[0] ** 2 + e[1] ** 2 + e[2] ** 2)
                rerr = np.sqrt(e[3] ** 2 + e[4] ** 2 + e[5] ** 2) / w
                if perr < 0.5 * pos_tol and rerr < 0.5 * rot_tol:
                    converged = True
                    break
                for k in range(dof):
                    J[3, k] *= w
                    J[4, k] *= w
                    J[5, k] *= w
                lam = 0.0
                for i in range(6):
                    lam += e[i] * e[i]
                if stall > 0 and it % stall == 0:
                    if lam > 0.25 * mark:  # the error has not halved since the last check: stuck
                        break
                    mark = lam
                lam += 1e-6
                _dls_step(J, e, lam, A, y, dq)
                if null_gain > 0.0 and dof > 6:  # pull towards the seed without moving the tool
                    for k in range(dof):
                        pull[k] = null_gain * (qa0[k] - q[k])
                    for i in range(6):
                        v = 0.0
                        for k in range(dof):
                            v += J[i, k] * pull[k]
                        Jp[i] = v
                    _dls_step(J, Jp, lam, A, y, dq2)
                    for k in range(dof):
                        dq[k] += pull[k] - dq2[k]
                step = 0.0
                for k in range(dof):
                    step = max(step, abs(dq[k]))
                scale = max_step / step if step > max_step else 1.0
                for k in range(dof):
                    q[k] = min(max(q[k] + scale * dq[k], lo[k]), hi[k])
            if not converged:
                continue
            dist = 0.0
            for k in range(dof):
                dist += (q[k] - qa0[k]) ** 2
            if dist < best_dist:
                best_dist = dist
                for k in range(dof):
                    best[k] = q[k]
            found += 1
            used = attempt + 1
            if found >= best_of:
                break
        for k in range(dof):
            out[b, k] = best[k] if found > 0 else q[k]
        attempts[b] = used
