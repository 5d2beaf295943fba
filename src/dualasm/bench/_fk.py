"""``dualasm bench fk``: batched forward kinematics against a per-configuration pinocchio loop
producing the same output (every link's world pose) on the same URDF."""

from __future__ import annotations

import statistics
import time
from typing import NamedTuple

import numpy as np

from ..extras import require
from ..robot import Robot, robot_urdf, robot_urdf_xml


def pinocchio_model(robot: Robot):
    """pinocchio and its model of the robot's URDF as the config describes it (mounted grippers
    included: the URDF as dualasm reads it, written out as XML)."""
    pin = require("pinocchio", "this benchmark")  # compiled, found via a .pth
    return pin, pin.buildModelFromXML(robot_urdf_xml(robot.config))


def pinocchio_fk(robot: Robot):
    """A per-configuration pinocchio loop: ``q (n, dof)`` (and jaw ``opening`` as for
    :meth:`Robot.fk`) -> ``(n, n_links, 4, 4)``. pinocchio takes a mimic joint as a joint of
    its own: it is set from the joint it mimics."""
    pin, model = pinocchio_model(robot)
    data = model.createData()
    cols = [model.idx_qs[model.getJointId(j)] for j in robot.tree.joints]
    mimics = [
        (model.idx_qs[model.getJointId(j.name)], robot.tree.joints.index(j.mimic.joint), j.mimic)
        for j in robot_urdf(robot.config).robot.joints
        if j.mimic is not None and model.existJointName(j.name)
    ]
    frames = [model.getFrameId(link) for link in robot.links]

    def fk(q: np.ndarray, opening=None) -> np.ndarray:
        full = robot.full_q(q, opening)
        qp = np.zeros((len(full), model.nq))
        qp[:, cols] = full
        for col, source, m in mimics:
            qp[:, col] = (1.0 if m.multiplier is None else m.multiplier) * full[:, source] + (m.offset or 0.0)
        out = np.empty((len(full), len(frames), 4, 4))
        for k, qk in enumerate(qp):
            pin.forwardKinematics(model, data, qk)
            pin.updateFramePlacements(model, data)
            for i, f in enumerate(frames):
                out[k, i] = data.oMf[f].homogeneous
        return out

    return fk


def _median_rate(fn, q: np.ndarray, runs: int) -> float:
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        fn(q)
        times.append(time.perf_counter() - t)
    return len(q) / statistics.median(times)


class FkResult(NamedTuple):
    ours: float
    """[configurations/s], the median over the runs."""
    pinocchio: float
    """[configurations/s] of the per-configuration loop."""
    ratio: float
    max_error: float
    """Largest difference of any link pose's entries between the two."""


def bench_fk(robot: Robot, n: int, runs: int, seed: int) -> FkResult:
    """Configurations/s (median over ``runs``) of ours and of the pinocchio loop, and their max deviation."""
    q = robot.sample(n, np.random.default_rng(seed))
    reference = pinocchio_fk(robot)
    robot.fk(q[:2])  # compile once, outside the timing
    ours_rate = _median_rate(robot.fk, q, runs)
    pin_rate = _median_rate(reference, q, max(1, runs // 2))
    error = float(np.abs(robot.fk(q) - reference(q)).max())
    return FkResult(ours_rate, pin_rate, ours_rate / pin_rate, error)
