"""Straight-line Cartesian moves of one arm (approach, lift, insertion, retreat): the TCP
follows a line (orientation interpolated along the shortest rotation), every waypoint solved
by IK seeded from the previous one, so the joints move continuously."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from ..geometry import Array, make_pose
from ..geometry.tolerances import FINAL_POS_TOL, FINAL_ROT_TOL
from ..robot import ArmChain, IkConfig, Robot, solve_ik
from ._rrt import Check, PathResult, RrtStats


def cartesian_line(T_start: Array, T_goal: Array, step: float = 0.005, rot_step: float = 0.05) -> Array:
    """Poses ``(k, 4, 4)`` from ``T_start`` to ``T_goal``: positions on the segment, at most
    ``step`` [m] and ``rot_step`` [rad] apart."""
    dp = np.linalg.norm(T_goal[:3, 3] - T_start[:3, 3])
    rots = Rotation.from_matrix(np.stack([T_start[:3, :3], T_goal[:3, :3]]))
    angle = (rots[0].inv() * rots[1]).magnitude()
    n = max(1, int(np.ceil(max(dp / step, angle / rot_step))))
    s = np.linspace(0.0, 1.0, n + 1)
    R = Slerp([0.0, 1.0], rots)(s).as_matrix()
    p = T_start[:3, 3] + s[:, None] * (T_goal[:3, 3] - T_start[:3, 3])
    return make_pose(R, p)


@dataclass(frozen=True)
class LineConfig:
    """A straight Cartesian move of the tool-centre point."""

    step: float = 0.005
    """Waypoints along the line at most this far apart [m]."""
    max_joint_jump: float = 0.1
    """Largest joint change between waypoints [rad] (more: a singularity or a joint limit)."""
    ik: IkConfig = field(default_factory=lambda: IkConfig(restarts=0, max_iter=50))
    """IK of each waypoint, seeded by the one before."""
    precise_end: bool = False
    """The last waypoint solved to ``FINAL_POS_TOL``/``FINAL_ROT_TOL`` (where a part is seated)."""


def linear_move(
    robot: Robot,
    side: str,
    q_start: Array,
    T_goal: Array,
    *,
    rng: np.random.Generator,
    check: Check | None = None,
    config: LineConfig | None = None,
) -> PathResult:
    """Move ``side``'s TCP from its pose at ``q_start`` (planned configuration) straight to
    ``T_goal``. Fails with a reason when a waypoint has no IK solution, when the joints would
    jump by more than ``config.max_joint_jump`` [rad] between waypoints, or when ``check``
    (given) rejects a waypoint. The path holds the arm's joints only."""
    config = config or LineConfig()
    step, max_joint_jump, ik, precise_end = config.step, config.max_joint_jump, config.ik, config.precise_end
    chain = ArmChain.from_robot(robot, side)
    q_start = np.asarray(q_start, dtype=float)
    poses = cartesian_line(robot.tcp(q_start, side)[0], np.asarray(T_goal, dtype=float), step)
    q = q_start.copy()
    final = replace(ik, pos_tol=FINAL_POS_TOL, rot_tol=FINAL_ROT_TOL, max_iter=max(ik.max_iter, 200))
    out = _batched(robot, side, q_start, poses, rng, ik, chain, max_joint_jump)
    if out is not None and precise_end:
        res = solve_ik(
            robot, side, poses[-1:], rng=rng, seed=_q_with(q_start, chain, out[-1]), config=final, chain=chain
        )
        if res.success[0] and np.max(np.abs(res.q[0, chain.columns] - out[-2])) <= max_joint_jump:
            out[-1] = res.q[0, chain.columns]
        else:
            out = None
    if out is not None:
        return _checked(np.array(out), check, chain.dof)
    out = [q_start[chain.columns]]
    for k, T in enumerate(poses[1:], start=1):  # sequential: each waypoint seeds the next
        settings = final if precise_end and k == len(poses) - 1 else ik
        res = solve_ik(robot, side, T[None], rng=rng, seed=q, config=settings, chain=chain)
        if not res.success[0]:
            return _failed(f"no IK at waypoint {k} of {len(poses) - 1}", chain.dof)
        qa = res.q[0, chain.columns]
        if np.max(np.abs(qa - out[-1])) > max_joint_jump:
            return _failed(f"joint jump at waypoint {k} (a singularity or joint limit)", chain.dof)
        q = res.q[0]
        out.append(qa)
    return _checked(np.array(out), check, chain.dof)


def _batched(robot, side, q_start, poses, rng, ik, chain, max_joint_jump) -> list | None:
    """Every waypoint solved in one call, all seeded from the start: the usual case for a short
    line. ``None`` when a waypoint has no solution or the joints would jump (then the line is
    solved waypoint by waypoint)."""
    res = solve_ik(robot, side, poses[1:], rng=rng, seed=q_start, config=replace(ik, restarts=0), chain=chain)
    if not res.success.all():
        return None
    path = np.vstack([q_start[chain.columns][None], res.q[:, chain.columns]])
    if np.max(np.abs(np.diff(path, axis=0))) > max_joint_jump:
        return None
    return list(path)


def _q_with(q: Array, chain: ArmChain, qa: Array) -> Array:
    out = np.array(q, dtype=float)
    out[chain.columns] = qa
    return out


def _checked(path: Array, check, dof: int) -> PathResult:
    if check is not None:
        codes = check(path)
        bad = np.flatnonzero(codes)
        if len(bad):
            causes = getattr(check, "causes", ("invalid",))
            return _failed(f"waypoint {int(bad[0])} invalid: {causes[int(codes[bad[0]]) - 1]}", dof)
    return PathResult("solved", "", path, RrtStats(nodes=len(path)))


def _failed(reason: str, dof: int) -> PathResult:
    return PathResult("failed", reason, np.zeros((0, dof)))
