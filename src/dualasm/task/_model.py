"""The task: parts with their start poses, and the assembly steps."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from ..geometry import Array
from ..parts import Part

ARMS = ("left", "right")


@dataclass(frozen=True, eq=False)
class TaskPart:
    """A part of the task and where it starts."""

    part: Part
    T_table_start: Array = field(repr=False)
    """Settled start pose ``(4, 4)`` in the table frame (z = 0 is the table top) [m]."""
    mesh_file: Path | None = None
    """The mesh file it was read from (``None`` for a procedural part)."""
    mesh_scale: float = 1.0
    pieces_file: Path | None = None
    """The file its convex pieces were read from (``None``: decomposed, or a builder's)."""
    builder: str | None = None
    params: dict = field(default_factory=dict, repr=False)
    grasps: Mapping[str, float] = field(default_factory=dict)
    """Grasp settings of this part (``GraspConfig`` fields), replacing the planner's."""

    @property
    def name(self) -> str:
        return self.part.name


@dataclass(frozen=True, eq=False)
class Step:
    """One assembly step: ``part`` joins the sub-assembly of all parts before it."""

    index: int
    """1-based."""
    part: str
    T_asm_part: Array = field(repr=False)
    """Assembled pose ``(4, 4)`` in the assembly frame (the first part's frame) [m]."""
    removal: Array
    """Unit removal direction ``(3,)``, assembly frame."""
    insert_distance: float
    """Length of the straight insertion along ``-removal`` [m]."""
    threshold_deg: float
    """Gravity keeps the part seated while angle(R_world_asm · removal, g) exceeds this [deg]."""
    inferred: tuple[str, ...] = ()
    """What the task file left out and the meshes gave (``removal``, ``insert_distance``)."""

    def inserting(self, along: Sequence[float]) -> Array:
        """``(len(along), 4, 4)``: the part's poses along its insertion, assembly frame, at the
        fractions ``along`` of the insertion distance (0 seated, 1 at the pre-insertion offset)."""
        T = np.repeat(self.T_asm_part[None], len(along), axis=0)
        T[:, :3, 3] += np.outer(along, self.removal * self.insert_distance)
        return T


class Seated(NamedTuple):
    """A placed part gravity must keep seated, and the directions along which it would leave."""

    part: str
    directions: Array
    """``(m, 3)`` unit directions, assembly frame."""
    threshold_deg: float


def gravity_rows(seated: Sequence[Seated]) -> tuple[Array, Array]:
    """The directions ``(m, 3)`` and thresholds ``(m,)`` [deg] of ``seated``, one row per direction."""
    if not seated:
        return np.zeros((0, 3)), np.zeros(0)
    return (
        np.vstack([s.directions for s in seated]),
        np.concatenate([np.full(len(s.directions), s.threshold_deg) for s in seated]),
    )


@dataclass(frozen=True, eq=False)
class Task:
    """A validated assembly task (see DESIGN §5)."""

    name: str
    description: str
    robot: str
    """Built-in robot id or a path to a robot config."""
    parts: tuple[TaskPart, ...]
    """In file order; the first is the base of the assembly (its frame is the assembly frame)."""
    steps: tuple[Step, ...]
    threshold_deg: float
    holding_arm: str | None = None
    """``"left"``/``"right"`` when the task fixes which arm holds the sub-assembly."""
    source: Path | None = None
    space: Mapping[str, Any] = field(default_factory=dict)
    """Assembly-space settings its plans need (``orientations``, ``spins``, ``center``,
    ``half_extent``, ``positions``: the planner's ``SpaceConfig`` fields), replacing the
    planner's defaults (a setting the user gives wins)."""
    cones: bool = False
    """``[gravity] cones``: the gravity constraint keeps every free direction of every loose
    placed part from gravity (cones from the meshes, see ``precedence.with_free_cones``), not
    each placed part's one removal direction."""
    free: tuple[tuple[Seated, ...], ...] | None = field(default=None, repr=False)
    """Per step (0-based), the loose parts of the sub-assembly it leaves and their free
    directions, once worked out (``None``: each placed part's removal direction)."""
    pending: bool = False
    """Some step's removal direction is left to the meshes and not yet worked out
    (``precedence.with_inferred_removals`` works it out; the planner does so first)."""

    def seated(self, k: int) -> tuple[Seated, ...]:
        """What gravity must keep seated on the sub-assembly of the first ``k`` steps: each loose
        part with its free directions (assembly frame) and its threshold; with no cones worked
        out, every placed part with its removal direction."""
        if k <= 0:
            return ()
        if self.free is not None:
            return self.free[k - 1]
        return tuple(Seated(s.part, s.removal[None], s.threshold_deg) for s in self.steps[:k])

    def part(self, name: str) -> TaskPart:
        for p in self.parts:
            if p.name == name:
                return p
        raise KeyError(name)

    @property
    def base(self) -> TaskPart:
        return self.parts[0]

    def assembled_with(self, name: str) -> list[str]:
        """The parts a grasp of ``name`` in the assembly must clear (with ``name``): every part for
        the base, which holds them all; the parts up to it for the others."""
        names = [p.name for p in self.parts]
        return names if name == names[0] else names[: names.index(name) + 1]

    def T_asm_part(self, name: str) -> Array:
        """Assembled pose of any part (identity for the base)."""
        for s in self.steps:
            if s.part == name:
                return s.T_asm_part
        if name == self.base.name:
            return np.eye(4)
        raise KeyError(name)

    def T_world_start(self, name: str, table_height: float) -> Array:
        """Start pose in the world frame, for a table top at ``table_height`` [m]."""
        T = self.part(name).T_table_start.copy()
        T[2, 3] += table_height
        return T
