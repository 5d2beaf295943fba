"""Start placements that leave the hands something to do: for each part, among its stable
resting faces, the one whose grasps most often work end to end: clear of the table and the
other parts where it rests, clear of the parts present in the assembly when it goes on, and, for
the base (held all through), clear of every later part's insertion. ``dualasm init`` uses it;
a start pose someone wrote by hand is theirs to keep."""

from __future__ import annotations

import numpy as np

from ..collision import ExactChecker, Obstacle, SphereModel
from ..errors import DualasmError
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
        useful = ga.free_in_assembly(name, task.assembled_with(name), config.along)
        if name == base:
            useful &= clear
        ranked = []
        for n in task.part(name).part.resting.normals:
            R = rotation_onto(n, DOWN)
            free = ga.free_on_table(name, _resting_pose(task, name, R, h), h)
            ranked.append((R, int((free & useful).sum())))
        out[name] = sorted(ranked, key=lambda r: -r[1])  # stable: ties keep the resting order
    return out


def check_clear_of_robot(task: Task, robot: Robot, model: SphereModel | None = None) -> None:
    """Every part at its start pose clear of the robot at its home configuration (coal, the
    part's convex pieces against the links' shapes); an error naming the part and the link
    otherwise: the arms start at home, so no plan could begin."""
    model = model or SphereModel.for_robot(robot)
    T_links = robot.fk(robot.home[None])[0]
    h = robot.config.table.height
    parts = [Obstacle.part(p.part, task.T_world_start(p.name, h), name=p.name) for p in task.parts]
    if ExactChecker(robot, model, parts).first_contact(T_links) is None:
        return
    for i, (p, part) in enumerate(zip(task.parts, parts, strict=True)):  # which part, and what it meets
        hit = ExactChecker(robot, model, [part]).first_contact(T_links)
        if hit is None:
            continue
        at = np.round(p.T_table_start[:3, 3], 3).tolist()
        top = float(np.ptp(p.part.mesh.vertices @ p.T_table_start[:3, :3].T, axis=0)[2])
        raise DualasmError(
            f"{task.source}: parts[{i}].start: {p.name} at xyz {at} m (table frame, {top * 1e3:.0f} mm tall "
            f"as it rests) runs into the robot's {hit[0]} at its home configuration; expected every part "
            "clear of the arms at home: move it out from under the arm, or rest it on a lower face"
        )
