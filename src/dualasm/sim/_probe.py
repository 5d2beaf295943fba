"""Gravity thresholds from physics: each step's part seated on the sub-assembly before it (held
still), gravity turned slowly away from the part's seat about an axis across its removal
direction, until the part leaves its seat. The angle between its removal direction and gravity
at that moment is what friction and shape allow; a threshold a margin above it is safe."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..extras import mujoco
from ..geometry import Array, axis_angle_to_matrix, frames_along, matrix_to_wxyz
from ..task import Task
from ._model import add_part_body
from ._replay import seat_errors, seat_overlaps
from ._settings import (
    FRICTION,
    IMPRATIO,
    OVERLAP_M,
    RATE_DEG_S,
    TIMESTEP,
    TOLERANCE_DEG,
    TOLERANCE_M,
    ProbeConfig,
)

#: Settling before gravity turns [s].
SETTLE_BEFORE_S = 0.5

#: [m/s^2]
G = 9.81


@dataclass(frozen=True)
class ProbeResult:
    step: int
    part: str
    threshold_deg: float
    """The task's threshold for this step."""
    left_at_deg: float | None
    """The largest angle between the removal direction and gravity [deg] at which the part left
    its seat over every axis tried (``None``: it stayed even upside down)."""
    axis: Array | None
    """The axis (assembly frame) of that run."""
    suggested_deg: float | None
    """``left_at_deg`` plus the margin, at most 180 (``None``: not measurable, see ``note``)."""
    note: str = ""


def _across(d: Array, k: int) -> list[Array]:
    """``k`` unit axes perpendicular to ``d``, evenly spaced over a full turn (opposite axes tip
    the part opposite ways, which an asymmetric seat tells apart)."""
    F = frames_along(np.asarray(d, dtype=float)[None])[0]  # columns x, y across d, and d
    e1, e2 = F[:, 1], -F[:, 0]
    return [np.cos(a) * e1 + np.sin(a) * e2 for a in np.arange(k) * 2 * np.pi / k]


def _seated_model(mj: Any, task: Task, s, friction: float, timestep: float) -> Any:
    """The parts before step ``s`` fixed at their assembled poses (assembly frame), and its part
    a free body on its seat."""
    names = [p.name for p in task.parts]
    spec = mj.MjSpec()
    spec.option.timestep = timestep
    spec.option.cone = mj.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = IMPRATIO
    bodies = []
    for name in [*names[: names.index(s.part)], s.part]:
        T = task.T_asm_part(name)
        pose = {"pos": T[:3, 3].tolist(), "quat": matrix_to_wxyz(T[:3, :3])}
        bodies.append(add_part_body(mj, spec, spec.worldbody, task, name, friction, **pose))
    bodies[-1].add_freejoint()  # the step's part
    return spec.compile()


def tilt_until_left(
    task: Task,
    step: int,
    axis: Array,
    *,
    friction: float = FRICTION,
    tolerance_m: float = TOLERANCE_M,
    tolerance_deg: float = TOLERANCE_DEG,
    rate_deg_s: float = RATE_DEG_S,
    timestep: float = TIMESTEP,
) -> float | None:
    """Seat step ``step``'s part on the parts before it (fixed, at their assembled poses in the
    assembly frame), then turn gravity from straight into the seat (angle 180° to the removal
    direction) about ``axis`` until the part leaves its tolerance. Returns the angle [deg]
    between the removal direction and gravity at that moment, ``None`` if it never left."""
    mj = mujoco()
    s = task.steps[step - 1]
    model = _seated_model(mj, task, s, friction, timestep)
    data = mj.MjData(model)
    T = s.T_asm_part
    b = model.body(f"part_{s.part}").id
    d = s.removal / np.linalg.norm(s.removal)
    com = np.asarray(task.part(s.part).part.com, dtype=float)[None]
    settle = int(SETTLE_BEFORE_S / timestep)
    n = settle + int(np.ceil(180.0 / rate_deg_s / timestep))
    for k in range(n):
        tilt = np.radians(max(0, k - settle) * timestep * rate_deg_s)
        model.opt.gravity[:] = axis_angle_to_matrix(axis, tilt) @ -d * G
        mj.mj_step(model, data)
        if k % 5:
            continue
        Tp = np.eye(4)
        Tp[:3, :3], Tp[:3, 3] = data.xmat[b].reshape(3, 3), data.xpos[b]
        drift, angle = seat_errors(np.eye(4), Tp[None], T[None], com, d[None])
        if drift[0] > tolerance_m or angle[0] > tolerance_deg:
            return 180.0 - float(np.degrees(tilt))
    return None


def probe_task(
    task: Task, config: ProbeConfig | None = None, progress: Callable[[str], None] | None = None
) -> list[ProbeResult]:
    """Every step's part tilted out of its seat about ``config.axes`` axes across its removal
    direction (see :func:`tilt_until_left`): the worst angle and the threshold it suggests
    (``config.margin_deg`` above it)."""
    config = config or ProbeConfig()
    physics, azimuths, margin_deg = config.physics, config.axes, config.margin_deg
    overlaps = seat_overlaps(task)
    out = []
    for s in task.steps:
        deep = sorted((d, m) for (p, m), d in overlaps.items() if p == s.part and d > OVERLAP_M)
        if deep:
            depth, mate = deep[-1]
            note = f"the convex pieces of {s.part} and {mate} overlap by {depth * 1e3:.1f} mm: unverifiable"
            out.append(ProbeResult(s.index, s.part, s.threshold_deg, None, None, None, note))
            continue
        worst, worst_axis = None, None
        for j, axis in enumerate(_across(s.removal, azimuths)):
            if progress is not None:
                progress(f"step {s.index} ({s.part}): axis {j + 1} of {azimuths}")
            left = tilt_until_left(
                task,
                s.index,
                axis,
                friction=physics.friction,
                tolerance_m=physics.tolerance_mm / 1e3,
                tolerance_deg=physics.tolerance_deg,
                rate_deg_s=config.rate,
                timestep=physics.timestep,
            )
            if left is not None and (worst is None or left > worst):
                worst, worst_axis = left, axis
        if worst is None:
            out.append(ProbeResult(s.index, s.part, s.threshold_deg, None, None, 0.0, "stays at every tilt"))
        elif worst >= 180.0 - 1e-9:
            note = "leaves its seat before gravity turns: not seated"
            out.append(ProbeResult(s.index, s.part, s.threshold_deg, worst, worst_axis, None, note))
        else:
            suggested = min(180.0, worst + margin_deg)
            out.append(ProbeResult(s.index, s.part, s.threshold_deg, worst, worst_axis, suggested))
    return out
