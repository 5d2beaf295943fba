"""Where parts travel as they are inserted, and which hands stay clear of them: the holding hand
keeps its grasp for every step, so it must clear every later part along its whole insertion,
and the other hand must clear the holding hand along the part's insertion."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..collision import ConvexSet, box_piece, gripper_boxes, hands_free, moved
from ..geometry import Array, make_pose
from ..grasps import GraspSet
from ..robot import GripperConfig
from ..task import Step, Task


def insertion_poses(task: Task, part: str, along: Sequence[float]) -> Array:
    """``(len(along), 4, 4)``: the part's poses along its insertion, assembly frame, at the
    fractions ``along`` of the insertion distance (0 seated, 1 at the pre-insertion offset)."""
    return next(s for s in task.steps if s.part == part).inserting(along)


def clear_of_insertions(
    task: Task,
    gripper: GripperConfig,
    grasps: GraspSet,
    along: Sequence[float],
    steps: Sequence[Step] | None = None,
) -> np.ndarray:
    """``(g,) bool``: holding grasps of the base (assembly frame) whose hand, closed on the base
    (its jaws at the grasp's width, as through the steps), clears every later part (of
    ``steps``, default all) at every point ``along`` its insertion. (Open by the approach
    margin, its fingers would stand aside of a part that meets their inner faces.)"""
    pieces = [
        moved(piece, T)
        for s in (task.steps if steps is None else steps)
        for T in insertion_poses(task, s.part, along)
        for piece in task.part(s.part).part.pieces
    ]
    return hands_free(gripper, grasps.T_part_tcp, grasps.width, ConvexSet(pieces), open_margin=0.0)[0]


def clear_of_hold(
    gripper: GripperConfig,
    task: Task,
    part: str,
    grasps: GraspSet,
    candidates: np.ndarray,
    T_asm_hold: Array,
    width: float,
    along: Sequence[float],
) -> np.ndarray:
    """``(g,) bool``: the grasps of ``part`` (among the ``candidates`` mask) whose hand, open by
    the approach margin, clears the holding hand (grasp ``T_asm_hold`` of the base, jaws at
    ``width`` [m]) at every point ``along`` the part's insertion, in the assembly frame."""
    out = np.zeros(len(grasps), dtype=bool)
    if not candidates.any():
        return out
    boxes = gripper_boxes(gripper, np.array([width]), 0.0)[0]
    hold = ConvexSet([box_piece(half, T_asm_hold @ make_pose(np.eye(3), centre)) for centre, half in boxes])
    rows = np.flatnonzero(candidates)
    out[rows] = hands_free(
        gripper,
        grasps.T_part_tcp[rows],
        grasps.width[rows],
        hold,
        T_world_frame=insertion_poses(task, part, along),
    ).all(axis=0)
    return out
