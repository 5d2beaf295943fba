"""Where everything is at every waypoint of a bundle: the robot's joints and every part's world
pose (carried parts by forward kinematics, the others where they were left)."""

from __future__ import annotations

from collections.abc import Iterator
from typing import NamedTuple

import numpy as np

from ..geometry import Array
from ..plan import Bundle


class Waypoint(NamedTuple):
    t: float
    """Seconds from the start of the plan."""
    segment: int
    q: Array
    """``(dof,)`` planned configuration."""
    opening: dict[str, float]
    parts: dict[str, Array]
    """Part name -> ``T_world_part``."""


def waypoints(bundle: Bundle) -> Iterator[Waypoint]:
    task = bundle.task
    h = float(bundle.data["table_height"])
    world = {p.name: task.T_world_start(p.name, h) for p in task.parts}
    for i, seg in enumerate(bundle.segments):
        opening = dict(seg.opening)  # absent: the robot config's jaws
        carried = {name: T for name, (_, T) in bundle.carried(seg).items()}
        for k in range(len(seg.q)):
            yield Waypoint(
                float(seg.t[k]), i, seg.q[k], opening, {**world, **{n: T[k] for n, T in carried.items()}}
            )
        for name, T in carried.items():
            world[name] = T[-1]


def pose_array(T: Array) -> tuple[Array, Array]:
    """Position and ``wxyz`` quaternion of a pose (MuJoCo's order)."""
    from scipy.spatial.transform import Rotation

    x, y, z, w = Rotation.from_matrix(T[:3, :3]).as_quat()
    return T[:3, 3].copy(), np.array([w, x, y, z])
