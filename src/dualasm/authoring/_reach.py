"""Where on the table an arm reaches a part from above, measured by IK: a grid of table
positions (x, y as in the world frame; the table frame only moves z to the top), each tried
with a top-down grasp at several yaws; a position counts as reached when at least half of the
yaws solve. Computed once per robot (cached by its files). And how tall a part may stand under
the robot at home (:class:`Headroom`)."""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np

from ..cache import cache_dir, content_key, save_arrays
from ..geometry import Array
from ..robot import IkConfig, Robot, solve_ik

#: Grid step [m] and extent of the map: x, and y on the arm's own side up to Y_REACH, on the
#: other side up to Y_ACROSS from the centre line y = 0 [m].
STEP = 0.02
X_RANGE = (0.0, 0.7)
Y_REACH = 0.6
Y_ACROSS = 0.2
#: IK restarts per target: a few, as most cells of the grid are out of reach (a cell reached only
#: after many restarts is at the edge, where a planner would struggle too).
RESTARTS = 8
#: Height [m] of the tool-centre point above the table top, and the yaws [deg] tried there.
GRASP_HEIGHT = 0.03
YAWS_DEG = (0.0, 45.0, 90.0, 135.0)
#: Bumped when the measurement changes.
REACH_VERSION = 2


@dataclass(frozen=True)
class ReachMap:
    """Table cells an arm reaches from above."""

    xs: Array
    ys: Array
    reached: np.ndarray
    """``(len(xs), len(ys)) bool``."""
    table: tuple[Array, Array] | None = None
    """The table top's lowest and highest corner ``(2,)`` each [m]: a point off it is not
    reached (``None``: the grid's cells decide alone)."""

    @classmethod
    def measure(cls, robot: Robot, side: str, *, use_cache: bool = True) -> ReachMap:
        key = content_key(
            robot.config.urdf.read_bytes(),
            json.dumps(
                [
                    side,
                    robot.home.tolist(),
                    sorted(robot.config.fixed.items()),
                    list(robot.arm(side).joints),
                    robot.arm(side).T_flange_tcp.tolist(),
                    robot.config.table.height,
                    STEP,
                    X_RANGE,
                    Y_REACH,
                    Y_ACROSS,
                    RESTARTS,
                    GRASP_HEIGHT,
                    YAWS_DEG,
                    REACH_VERSION,
                ]
            ),
        )
        path = cache_dir() / f"reach-{robot.config.name}-{side}-{key}.npz"
        t = robot.config.table
        table = (np.asarray(t.center) - np.asarray(t.size) / 2, np.asarray(t.center) + np.asarray(t.size) / 2)
        if use_cache and path.is_file():
            with np.load(path, allow_pickle=False) as data:
                return cls(data["xs"], data["ys"], data["reached"], table)
        xs = np.arange(X_RANGE[0], X_RANGE[1] + 1e-9, STEP)
        ys = (
            np.arange(-Y_ACROSS, Y_REACH + 1e-9, STEP)
            if side == "left"
            else np.arange(-Y_REACH, Y_ACROSS + 1e-9, STEP)
        )
        X, Y = np.meshgrid(xs, ys, indexing="ij")
        T = _top_down(X.ravel(), Y.ravel(), robot.config.table.height + GRASP_HEIGHT)
        config = IkConfig(restarts=RESTARTS)
        solved = solve_ik(
            robot, side, T.reshape(-1, 4, 4), rng=np.random.default_rng(0), config=config
        ).success
        reached = solved.reshape(X.size, len(YAWS_DEG)).mean(axis=1).reshape(X.shape) >= 0.5
        if use_cache:
            save_arrays(path, {"xs": xs, "ys": ys, "reached": reached})
        return cls(xs, ys, reached, table)

    def contains(self, points: Array) -> np.ndarray:
        """``(n,) bool``: whether each table point ``(n, 2)`` [m] lies in a reached cell (and on
        the table)."""
        p = np.atleast_2d(points)
        i = np.rint((p[:, 0] - self.xs[0]) / STEP).astype(int)
        j = np.rint((p[:, 1] - self.ys[0]) / STEP).astype(int)
        inside = (i >= 0) & (i < len(self.xs)) & (j >= 0) & (j < len(self.ys))
        out = np.zeros(len(p), dtype=bool)
        out[inside] = self.reached[i[inside], j[inside]]
        if self.table is not None:
            out &= np.all((p[:, :2] >= self.table[0]) & (p[:, :2] <= self.table[1]), axis=1)
        return out

    def holds(self, centres: Array, footprint: Array) -> np.ndarray:
        """``(n,) bool``: whether a ``(2,)`` footprint [m] centred at each of ``centres (n, 2)``
        has all four corners in reached cells."""
        corners = np.asarray(centres)[:, None, :] + _CORNERS * np.asarray(footprint, dtype=float)
        return np.asarray(self.contains(corners.reshape(-1, 2)).reshape(-1, 4).all(axis=1))

    @property
    def cells(self) -> Array:
        """``(k, 2)`` the reached cells' centres [m]."""
        i, j = np.nonzero(self.reached)
        return np.column_stack([self.xs[i], self.ys[j]])


_CORNERS = np.array([[-1.0, -1.0], [1.0, -1.0], [-1.0, 1.0], [1.0, 1.0]]) / 2


@dataclass(frozen=True)
class Headroom:
    """How tall a part may stand on each table cell and stay clear of the robot at its home
    configuration: the height [m] above the table top of the lowest point of the robot's
    collision spheres over the cell (``inf`` where nothing of the robot is above it)."""

    xs: Array
    ys: Array
    height: Array
    """``(len(xs), len(ys))`` [m] above the table top."""

    @classmethod
    def measure(cls, robot: Robot) -> Headroom:
        from ..collision import SphereModel

        model = SphereModel.for_robot(robot)
        centres = model.world_centres(robot.fk(robot.home[None]))[0]  # (S, 3)
        radius = model.radius + STEP / np.sqrt(2.0)  # a sphere over any point of the cell
        xs = np.arange(X_RANGE[0], X_RANGE[1] + 1e-9, STEP)
        ys = np.arange(-Y_REACH, Y_REACH + 1e-9, STEP)
        X, Y = np.meshgrid(xs, ys, indexing="ij")
        d2 = (X[..., None] - centres[:, 0]) ** 2 + (Y[..., None] - centres[:, 1]) ** 2
        bottom = np.where(d2 < radius**2, centres[:, 2] - np.sqrt(np.maximum(radius**2 - d2, 0.0)), np.inf)
        return cls(xs, ys, bottom.min(axis=-1) - robot.config.table.height)

    def under(self, centres: Array, footprint: Array) -> Array:
        """``(n,)`` the headroom [m] over a ``(2,)`` footprint centred at each of ``centres (n, 2)``:
        the least over the cells it covers (``inf`` off the map)."""
        c, half = np.atleast_2d(centres), np.asarray(footprint, dtype=float) / 2
        inside_x = np.abs(self.xs[None] - c[:, :1]) <= half[0] + STEP / 2  # (n, len(xs))
        inside_y = np.abs(self.ys[None] - c[:, 1:]) <= half[1] + STEP / 2
        covered = inside_x[:, :, None] & inside_y[:, None, :]
        return np.where(covered, self.height[None], np.inf).min(axis=(1, 2))


def _top_down(x: Array, y: Array, z: float) -> Array:
    """``(n, yaws, 4, 4)`` tool frames over each point: approach (+x) straight down, the jaws'
    axis (+y) turned by each yaw about the vertical."""
    yaw = np.radians(np.asarray(YAWS_DEG))
    T = np.zeros((len(x), len(yaw), 4, 4))
    T[..., :3, 0] = [0.0, 0.0, -1.0]
    T[..., 0, 1], T[..., 1, 1] = np.cos(yaw), np.sin(yaw)
    T[..., 0, 2], T[..., 1, 2] = np.sin(yaw), -np.cos(yaw)  # z = x × y
    T[..., 0, 3], T[..., 1, 3] = x[:, None], y[:, None]
    T[..., 2, 3], T[..., 3, 3] = z, 1.0
    return T
