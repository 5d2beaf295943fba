"""``dualasm bench ik``: batched IK against a per-target loop of pinocchio's closed-loop IK
(the damped least-squares iteration of pinocchio's documentation), same targets, restarts,
iteration caps and tolerances."""

from __future__ import annotations

import time
from typing import NamedTuple

import numpy as np

from ..robot import IkConfig, Robot, solve_ik
from ._fk import pinocchio_model


def _pinocchio_arm(robot: Robot, side: str):
    pin, model = pinocchio_model(robot)
    full = robot.full_q(robot.home)[0]
    arm_joints = [robot.joint_names[c] for c in robot.arm_columns[side]]
    q_ref = np.zeros(model.nq)
    for name, value in zip(robot.tree.joints, full, strict=True):
        q_ref[model.idx_qs[model.getJointId(name)]] = value
    # every joint but the arm's, mimic joints too (pinocchio has them as joints of their own)
    lock = [i for i in range(1, model.njoints) if model.names[i] not in arm_joints]
    reduced = pin.buildReducedModel(model, lock, q_ref)
    flange = reduced.getFrameId(robot.arm(side).flange)
    frame = reduced.frames[flange]
    placement = frame.placement * pin.SE3(robot.arm(side).T_flange_tcp)
    tcp = reduced.addFrame(
        pin.Frame("dualasm_tcp", frame.parentJoint, flange, placement, pin.FrameType.OP_FRAME)
    )
    return pin, reduced, tcp


def pinocchio_ik(
    robot: Robot, side: str, T_world_tcp: np.ndarray, rng: np.random.Generator, config: IkConfig | None = None
) -> np.ndarray:
    """Success mask of a per-target pinocchio IK loop."""
    config = config or IkConfig()
    pin, model, tcp = _pinocchio_arm(robot, side)
    data = model.createData()
    lo, hi = model.lowerPositionLimit, model.upperPositionLimit
    cols = robot.arm_columns[side]
    W = np.diag([1.0, 1.0, 1.0, config.rot_weight, config.rot_weight, config.rot_weight])
    success = np.zeros(len(T_world_tcp), dtype=bool)
    for i, T in enumerate(T_world_tcp):
        starts = [robot.home[cols], *rng.uniform(lo, hi, (config.restarts, len(cols)))]
        for start in starts:
            q = np.array(start)
            for _ in range(config.max_iter):
                pin.framesForwardKinematics(model, data, q)
                current = data.oMf[tcp]
                e = np.concatenate([T[:3, 3] - current.translation, pin.log3(T[:3, :3] @ current.rotation.T)])
                if (
                    np.linalg.norm(e[:3]) < 0.5 * config.pos_tol
                    and np.linalg.norm(e[3:]) < 0.5 * config.rot_tol
                ):
                    success[i] = True
                    break
                J = W @ pin.computeFrameJacobian(model, data, q, tcp, pin.LOCAL_WORLD_ALIGNED)
                ew = W @ e
                dq = J.T @ np.linalg.solve(J @ J.T + (ew @ ew + 1e-6) * np.eye(6), ew)
                step = np.abs(dq).max()
                if step > config.max_step:
                    dq *= config.max_step / step
                q = np.clip(q + dq, lo, hi)
            if success[i]:
                break
    return success


class ArmIk(NamedTuple):
    """One arm's IK: solves/s and the share solved, ours and the pinocchio loop's."""

    ours: float
    ours_success: float
    pinocchio: float
    pinocchio_success: float

    @property
    def ratio(self) -> float:
        return self.ours / self.pinocchio


def bench_ik(robot: Robot, n: int, runs: int, seed: int, n_reference: int) -> dict[str, ArmIk]:
    """Per arm, :class:`ArmIk` on ``n`` reachable targets (the loop on ``n_reference``)."""
    rng = np.random.default_rng(seed)
    out: dict[str, ArmIk] = {}
    for side in ("left", "right"):
        q = np.tile(robot.home, (n, 1))
        cols = robot.arm_columns[side]
        q[:, cols] = rng.uniform(robot.lower[cols], robot.upper[cols], (n, len(cols)))
        T = robot.tcp(q, side)
        solve_ik(robot, side, T[:4], rng=rng)  # compile outside the timing
        times, rates = [], []
        for r in range(runs):
            t = time.perf_counter()
            res = solve_ik(robot, side, T, rng=np.random.default_rng(seed + r))
            times.append(time.perf_counter() - t)
            rates.append(res.rate)
        t = time.perf_counter()
        ref = pinocchio_ik(robot, side, T[:n_reference], np.random.default_rng(seed))
        ref_time = time.perf_counter() - t
        out[side] = ArmIk(
            n / float(np.median(times)), float(np.median(rates)), n_reference / ref_time, float(ref.mean())
        )
    return out
