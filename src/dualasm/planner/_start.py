"""Start placements that leave the hands something to do: for each part, among its stable
resting faces, the one whose grasps most often work end to end: clear of the table and the
other parts where it rests, clear of the parts present in the assembly when it goes on, and, for
the base (held all through), clear of every later part's insertion. ``dualasm init`` uses it;
a start pose someone wrote by hand is theirs to keep."""

from __future__ import annotations

import numpy as np

from ..geometry import Array, rotation_onto
from ..robot import Robot
from ..space import GASpace
from ..task import Task
from ._config import SelectConfig
from ._insertion import clear_of_insertions

DOWN = np.array([0.0, 0.0, -1.0])


def _resting_pose(task: Task, name: str, R: Array, table_height: float) -> Array:
    """The part's start pose turned to ``R`` (table frame rotation), at the same xy, resting on the table."""
    p = task.part(name)
    T = task.T_world_start(name, table_height).copy()
    T[:3, :3] = R
    T[2, 3] = table_height - float((p.part.mesh.vertices @ R.T)[:, 2].min())
    return T


def start_rotations(
    task: Task, robot: Robot, ga: GASpace, config: SelectConfig | None = None
) -> dict[str, list[tuple[Array, int]]]:
    """Per part: the rotations ``(3, 3)`` (table frame) of its stable placements with how many
    of its grasps work end to end there, the most first."""
    config = config or SelectConfig()
    h = robot.config.table.height
    names = [p.name for p in task.parts]
    base = task.base.name
    clear = clear_of_insertions(task, robot.arm("left").gripper, ga.grasps[base], config.along)
    out = {}
    for name in names:
        useful = ga.free_in_assembly(name, task.assembled_with(name))
        if name == base:
            useful &= clear
        ranked = []
        for n in task.part(name).part.resting.normals:
            R = rotation_onto(n, DOWN)
            free = ga.free_on_table(name, _resting_pose(task, name, R, h), h)
            ranked.append((R, int((free & useful).sum())))
        out[name] = sorted(ranked, key=lambda r: -r[1])  # stable: ties keep the resting order
    return out
