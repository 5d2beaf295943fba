"""The plan as CSV: one row per waypoint with time, step, segment, kind, every joint and both
jaw openings."""

from __future__ import annotations

import csv
from pathlib import Path

from ..plan import Plan
from ..robot import ARMS
from ._trajectory import trajectories


def write_csv(plan: Plan, path: str | Path) -> int:
    """Write ``path``; returns the number of rows. Columns: ``t`` [s from the start of the plan],
    ``step``, ``segment``, ``kind``, one per joint of ``robot.joints`` [rad or m], then
    ``left_gripper`` and ``right_gripper`` (jaw openings [m])."""
    joints = plan.robot.joint_names
    rows = 0
    with Path(path).open("w", newline="", encoding="utf-8") as f:
        out = csv.writer(f)
        out.writerow(["t", "step", "segment", "kind", *joints, *(f"{side}_gripper" for side in ARMS)])
        for seg in trajectories(plan):
            for dt, q in zip(seg.time_from_start, seg.positions, strict=True):
                jaws = [repr(seg.gripper[side]) for side in ARMS]
                out.writerow(
                    [repr(seg.start + float(dt)), seg.step, seg.name, seg.kind, *map(repr, q.tolist()), *jaws]
                )
                rows += 1
    return rows
