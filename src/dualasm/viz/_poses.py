"""Where everything is at every waypoint of a plan: the robot's joints and every part's world
pose (carried parts by forward kinematics, the others where they were left)."""

from __future__ import annotations

from collections.abc import Iterator
from typing import NamedTuple

import numpy as np

from ..geometry import Array, matrix_to_wxyz
from ..plan import Plan


class Waypoint(NamedTuple):
    t: float
    """Seconds from the start of the plan."""
    segment: int
    q: Array
    """``(dof,)`` planned configuration."""
    opening: dict[str, float]
    parts: dict[str, Array]
    """Part name -> ``T_world_part``."""
    loose: tuple[Seated, ...] = ()
    """The parts seated on the carried base (empty while nothing carries it)."""


class Seated(NamedTuple):
    """A part seated on the carried sub-assembly, at one waypoint."""

    part: str
    removal_world: Array
    """``(3,)`` its removal direction in the world."""
    angle_deg: float
    """Between that direction and gravity [deg]; it stays seated while above ``threshold_deg``."""
    threshold_deg: float


def waypoints(plan: Plan) -> Iterator[Waypoint]:
    task = plan.task
    h = float(plan.table_height)
    world = {p.name: task.T_world_start(p.name, h) for p in task.parts}
    for i, seg in enumerate(plan.segments):
        opening = dict(seg.opening)  # absent: the robot config's jaws
        by_hand = plan.carried(seg)
        carried = {name: T for name, (_, T) in by_hand.items()}
        loose = plan.loose(by_hand)
        for k in range(len(seg.q)):
            seated = tuple(
                Seated(s.part, s.removal_world[k], float(s.angle_deg[k]), s.threshold_deg) for s in loose
            )
            parts = {**world, **{n: T[k] for n, T in carried.items()}}
            yield Waypoint(float(seg.times[k]), i, seg.q[k], opening, parts, seated)
        for name, T in carried.items():
            world[name] = T[-1]


def pose_array(T: Array) -> tuple[Array, Array]:
    """Position and ``wxyz`` quaternion (MuJoCo's and viser's order) of a pose ``(4, 4)``, or of
    poses ``(n, 4, 4)`` as ``(n, 3)`` and ``(n, 4)``."""
    T = np.asarray(T, dtype=float)
    return T[..., :3, 3].copy(), matrix_to_wxyz(T[..., :3, :3])
