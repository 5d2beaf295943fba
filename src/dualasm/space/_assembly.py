"""The assembly space: positions in a box in front of the robot × orientations, and the
gravity filter applied to it before any collision or IK work."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..config import check_fields, config_error
from ..errors import DualasmError
from ..geometry import DIRECTION_SETS, Array, directions, make_pose, orientation_set
from ..gravity import gravity_ok, removal_angles
from ..task import Task, gravity_rows

#: The most assembly poses a space may hold, and what each costs in memory as the planner uses it
#: (the pose, and the IK of two arms for a few hundred grasps) [bytes].
MAX_POSES = 200_000
_BYTES_PER_POSE = 128 + 2 * 300 * 15 * 8


@dataclass(frozen=True)
class SpaceConfig:
    positions: int = 9
    """Assembly positions sampled in the box."""
    center: tuple[float, float, float] = (0.34, 0.0, 0.14)
    """Centre of the box of positions, world frame [m] (in the air between the hands)."""
    half_extent: tuple[float, float, float] = (0.04, 0.06, 0.05)
    """Half size of the box [m]."""
    orientations: str = "icosphere1"
    """Orientation set (directions) of geometry.DIRECTION_SETS."""
    spins: int = 12
    """Turns about each direction (every 30 degrees: a sub-assembly held level, as the
    blocks' plate must be, can only turn about the vertical)."""

    def __post_init__(self) -> None:
        check_fields(self, positive=("positions", "spins"), choices={"orientations": DIRECTION_SETS})
        if any(not h >= 0 for h in self.half_extent):
            raise config_error("half_extent", self.half_extent, "half sizes >= 0 [m]")


def positions(config: SpaceConfig) -> Array:
    """``(n, 3)``: the box centre first, then a Halton sequence over the box (deterministic)."""
    c, h = np.asarray(config.center, dtype=float), np.asarray(config.half_extent, dtype=float)
    rest = halton(config.positions, 3)[1:]  # the first point is a corner
    return np.vstack([c, c + (2 * rest - 1) * h])


def halton(n: int, d: int) -> Array:
    """The first ``n`` points ``(n, d)`` of the unscrambled Halton sequence in [0, 1)^d (bases:
    the first ``d`` primes), starting at the origin as scipy's ``qmc.Halton(scramble=False)``."""
    primes = [2, 3, 5, 7, 11, 13, 17, 19, 23, 29][:d]
    out = np.zeros((n, d))
    for j, b in enumerate(primes):
        i = np.arange(n)
        f = 1.0 / b
        while np.any(i > 0):
            out[:, j] += f * (i % b)
            i //= b
            f /= b
    return out


@dataclass(frozen=True, eq=False)
class AssemblySpace:
    """Candidate poses of the assembly frame: every position × every orientation."""

    T_world_asm: Array = field(repr=False)
    """``(n_positions * n_orientations, 4, 4)``, position-major."""
    n_positions: int
    n_orientations: int

    @classmethod
    def for_task(cls, task: Task, config: SpaceConfig = SpaceConfig()) -> AssemblySpace:
        """Poses that put the assembled product's bounding-box centre at each position; more than
        ``MAX_POSES`` are refused up front, with what they would take."""
        n = config.positions * len(directions(config.orientations)) * config.spins
        if n > MAX_POSES:
            d, gib = len(directions(config.orientations)), n * _BYTES_PER_POSE / 2**30
            raise DualasmError(
                f"assembly space: {config.positions} positions x {d} directions x {config.spins} spins = "
                f"{n:,} poses (about {gib:.1f} GiB with their IK); expected at most {MAX_POSES:,}"
            )
        R = orientation_set(config.orientations, config.spins)
        P = positions(config)
        centre = assembled_centre(task)
        T = make_pose(R[None], P[:, None] - np.einsum("oij,j->oi", R, centre)[None])
        return cls(T.reshape(-1, 4, 4), len(P), len(R))

    def __len__(self) -> int:
        return len(self.T_world_asm)

    def feasible(self, removals: Array, thresholds_deg: Array) -> np.ndarray:
        """``(n,) bool``: poses where every given removal direction passes its threshold."""
        return gravity_ok(self.T_world_asm[:, :3, :3], removals, thresholds_deg)

    def for_step(self, task: Task, k: int, include_added: bool = True) -> np.ndarray:
        """Indices of the poses allowed for step ``k`` (1-based): the parts placed before it, and
        the part it adds (it must stay once released) unless ``include_added`` is False."""
        seated = task.seated(k if include_added else k - 1)
        if include_added and task.free is not None:  # free cones: a part step k locks in is loose
            seated = (*seated, *task.seated(k - 1))  # until the step's part is in
        removals, thresholds = gravity_rows(seated)
        return np.flatnonzero(self.feasible(removals, thresholds))

    def why_none_seated(self, task: Task, k: int) -> str:
        """Why no pose passes the gravity filter at step ``k``: the two free directions of placed
        parts that are the most opposed, and the largest threshold that would leave poses."""
        seated = task.seated(k)
        d, _ = gravity_rows(seated)
        d = d / np.linalg.norm(d, axis=1, keepdims=True)
        owner = [s for s in seated for _ in s.directions]
        R = self.T_world_asm[: self.n_orientations, :3, :3]  # position-major: each orientation once
        best = float(removal_angles(R, d).min(axis=1).max())
        lines = []
        if len(d) > 1:
            cos = d @ d.T
            i, j = np.unravel_index(np.argmin(cos), cos.shape)
            apart = float(np.degrees(np.arccos(np.clip(cos[i, j], -1.0, 1.0))))
            a, b = owner[int(i)], owner[int(j)]
            who = f"{a.part} slides off along directions" if a is b else f"{a.part} and {b.part} slide off"
            lines.append(
                f"{who} {apart:.0f} deg apart, so no orientation keeps both more than "
                f"{a.threshold_deg:g} and {b.threshold_deg:g} deg from gravity"
                if apart > 90.0
                else f"{who} {apart:.0f} deg apart"
            )
        lines.append(
            f"the best pose keeps every placed part {best:.1f} deg from gravity: thresholds below that "
            "leave poses (--threshold-deg, or the steps' threshold_deg)"
        )
        return "; ".join(lines)


def assembled_centre(task: Task) -> Array:
    """Centre ``(3,)`` of the assembled product's bounding box, assembly frame [m]."""
    corners = []
    for p in task.parts:
        b = p.part.mesh.bounds
        T = task.T_asm_part(p.name)
        box = np.array(np.meshgrid(*b.T, indexing="ij")).reshape(3, -1).T
        corners.append(box @ T[:3, :3].T + T[:3, 3])
    pts = np.concatenate(corners)
    return (pts.min(axis=0) + pts.max(axis=0)) / 2
