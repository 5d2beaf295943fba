"""The world as the motions leave it: the robot's configuration, what each hand carries, how far
its jaws are open and where the parts rest on the table. A :class:`WorldState` is frozen; each
change returns a new one."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace

from ..geometry import Array, invert
from ..plan import Kind, Segment, Status
from ..robot import ARMS, Robot
from ..task import Task


@dataclass(frozen=True, eq=False)
class WorldState:
    q: Array = field(repr=False)
    """``(dof,)`` planned configuration."""
    attached: Mapping[str, Mapping[str, Array]] = field(repr=False)
    """Per arm: part name -> ``T_tcp_part``."""
    opening: Mapping[str, float]
    """Per arm: jaw opening [m]."""
    on_table: Mapping[str, Array] = field(repr=False)
    """Part name -> world pose of the parts resting on the table."""

    @classmethod
    def at_start(cls, task: Task, robot: Robot) -> WorldState:
        """At home, jaws fully open, every part at its start pose."""
        h = robot.config.table.height
        return cls(
            robot.home.copy(),
            {side: {} for side in ARMS},
            {side: robot.arm(side).gripper.stroke for side in ARMS},
            {p.name: task.T_world_start(p.name, h) for p in task.parts},
        )

    def tcp(self, robot: Robot, arm: str) -> Array:
        return robot.tcp(self.q, arm)[0]

    def moved_to(self, q: Array) -> WorldState:
        return replace(self, q=q.copy())

    def opened(self, arm: str, opening: float) -> WorldState:
        return replace(self, opening={**self.opening, arm: opening})

    def picked(self, robot: Robot, arm: str, name: str) -> WorldState:
        """The hand takes part ``name`` off the table where it rests (no jump)."""
        on_table = dict(self.on_table)
        T_tcp_part = invert(self.tcp(robot, arm)) @ on_table.pop(name)
        return replace(self, attached=_with(self.attached, arm, name, T_tcp_part), on_table=on_table)

    def set_down(self, robot: Robot, arm: str, name: str) -> WorldState:
        """The hand lets part ``name`` go onto the table where it is."""
        attached = {side: dict(parts) for side, parts in self.attached.items()}
        T_world_part = self.tcp(robot, arm) @ attached[arm].pop(name)
        return replace(self, attached=attached, on_table={**self.on_table, name: T_world_part})

    def handed_over(self, robot: Robot, giver: str, taker: str, name: str) -> WorldState:
        """Part ``name`` goes from the ``giver``'s hand to the ``taker``'s (released onto what
        the taker holds), where it is."""
        attached = {side: dict(parts) for side, parts in self.attached.items()}
        T_world_part = self.tcp(robot, giver) @ attached[giver].pop(name)
        attached[taker][name] = invert(self.tcp(robot, taker)) @ T_world_part
        return replace(self, attached=attached)


def _with(attached: Mapping[str, Mapping[str, Array]], arm: str, name: str, T: Array) -> dict:
    out = {side: dict(parts) for side, parts in attached.items()}
    out[arm][name] = T
    return out


@dataclass(frozen=True, eq=False)
class Motion:
    """Segments from a state and the state they leave, or why they could not be planned
    (``step``, ``arm`` and ``kind`` of the motion that failed)."""

    status: Status
    reason: str
    segments: tuple[Segment, ...]
    state: WorldState
    step: int = 0
    arm: str = ""
    kind: Kind | None = None

    @property
    def solved(self) -> bool:
        return self.status == "solved"
