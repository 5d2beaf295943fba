"""``Robot``: a URDF's kinematic tree plus a robot config, with batched kinematics over the
planned joint vector (waist joints, then the left arm, then the right arm)."""

from __future__ import annotations

import functools
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import DualasmError
from ..geometry import Array
from ..geometry.tolerances import JOINT_ATOL
from ._config import ARMS, ArmConfig, RobotConfig
from ._kinematics import KinematicTree
from ._urdf import robot_urdf


@dataclass(frozen=True, eq=False)
class Robot:
    config: RobotConfig
    tree: KinematicTree
    joint_names: tuple[str, ...]
    """The planned joint vector: waist joints, left arm, right arm."""
    to_full: np.ndarray = field(repr=False)
    """``(n_planned,)`` column of each planned joint in the URDF's full joint vector."""
    full_default: Array = field(repr=False)
    """Full joint vector with the config's fixed values, into which planned joints are written."""
    arm_columns: dict[str, np.ndarray] = field(repr=False)
    """Per arm, its joints' columns in the planned vector."""
    flange_index: dict[str, int] = field(repr=False)

    @classmethod
    def load(cls, name_or_path: str | Path = "nextage") -> Robot:
        """A built-in robot by name (``nextage``) or a robot config file (TOML naming its URDF)."""
        config = RobotConfig.load(name_or_path)
        return cls.from_config(config)

    @classmethod
    def from_config(cls, config: RobotConfig) -> Robot:
        tree = KinematicTree.from_yourdfpy(robot_urdf(config), config.urdf)
        where = config.source or config.name
        names = list(config.waist) + [j for side in ARMS for j in config.arms[side].joints]
        if len(set(names)) != len(names):
            raise DualasmError(f"{where}: a joint is listed twice among waist and arm joints: {names}")
        to_full = np.array([_joint(tree, j, where) for j in names], dtype=np.int64)
        full = np.zeros(len(tree.joints))
        for j, value in config.fixed.items():
            full[_joint(tree, j, where)] = value
        columns, start = {}, len(config.waist)
        for side in ARMS:
            n = len(config.arms[side].joints)
            columns[side] = np.arange(start, start + n)
            start += n
        flanges = {}
        for side in ARMS:
            try:
                flanges[side] = tree.link_index(config.arms[side].flange)
            except DualasmError as exc:
                raise DualasmError(f"{where}: arms.{side}.flange: {exc}") from None
        robot = cls(config, tree, tuple(names), to_full, full, columns, flanges)
        home = robot.home
        bad = (home < robot.lower - JOINT_ATOL) | (home > robot.upper + JOINT_ATOL)
        if bad.any():
            raise DualasmError(
                f"{where}: home configuration outside the joint limits at "
                f"{[names[i] for i in np.flatnonzero(bad)]}"
            )
        return robot

    @property
    def dof(self) -> int:
        return len(self.joint_names)

    @property
    def lower(self) -> Array:
        return self.tree.lower[self.to_full]

    @property
    def upper(self) -> Array:
        return self.tree.upper[self.to_full]

    @property
    def velocity(self) -> Array:
        return self.tree.velocity[self.to_full]

    @property
    def home(self) -> Array:
        return np.concatenate([self.config.waist_home, *(self.config.arms[s].home for s in ARMS)])

    @property
    def links(self) -> tuple[str, ...]:
        return self.tree.links

    def arm(self, side: str) -> ArmConfig:
        return self.config.arms[side]

    def full_q(self, q: Array, opening: Mapping[str, float | Array] | None = None) -> Array:
        """Planned joint vectors ``(n, dof)`` -> the URDF's full joint vectors; ``opening`` sets
        a gripper's jaw opening [m] (each of its joints at half of what it exceeds the gripper's
        ``closed_width`` by) where the URDF models the jaws, instead of the config's fixed values."""
        q = np.atleast_2d(np.asarray(q, dtype=float))
        if q.shape[-1] != self.dof:
            raise DualasmError(
                f"q has {q.shape[-1]} columns; expected {self.dof} ({', '.join(self.joint_names)})"
            )
        full = np.empty((q.shape[0], len(self.full_default)))
        full[:] = self.full_default
        full[:, self.to_full] = q
        for side, width in (opening or {}).items():
            gripper = self.arm(side).gripper
            if gripper.joints:
                full[:, self._jaw_columns[side]] = (
                    np.maximum(np.asarray(width) - gripper.closed_width, 0.0)[..., None] / 2
                )
        return full

    @functools.cached_property
    def _jaw_columns(self) -> dict[str, np.ndarray]:
        """Per arm, the full vector's columns of the joints that open its jaws."""
        return {
            side: np.array([self.tree.joint_index(j) for j in self.arm(side).gripper.joints], dtype=np.int64)
            for side in ARMS
        }

    @functools.cached_property
    def arm_links(self) -> dict[str, frozenset[int]]:
        """Per arm, the links whose pose its joints move (its links, its hand and jaws); the
        other links' poses do not depend on them."""
        tree, out = self.tree, {}
        for side in ARMS:
            driven = set(self.to_full[self.arm_columns[side]].tolist())
            moved: set[int] = set()
            for i in range(len(tree.links)):  # parents come before children
                if int(tree.q_index[i]) in driven or int(tree.parent[i]) in moved:
                    moved.add(i)
            out[side] = frozenset(moved)
        return out

    def fk(self, q: Array, opening: Mapping[str, float | Array] | None = None) -> Array:
        """World poses of every link ``(n, n_links, 4, 4)`` for planned configurations ``q (n, dof)``
        (jaws as ``opening`` says, see :meth:`full_q`)."""
        return self.tree.fk(self.full_q(q, opening))

    def fk_numpy(self, q: Array, opening: Mapping[str, float | Array] | None = None) -> Array:
        """:meth:`fk` without the compiled kernel (see :meth:`KinematicTree.fk_numpy`)."""
        return self.tree.fk_numpy(self.full_q(q, opening))

    def tcp(self, q: Array, side: str) -> Array:
        """World poses of one arm's tool-centre point ``(n, 4, 4)``."""
        Ts = self.fk(q)
        return Ts[:, self.flange_index[side]] @ self.arm(side).T_flange_tcp

    def sample(self, n: int, rng: np.random.Generator) -> Array:
        """Uniform configurations ``(n, dof)`` within the joint limits."""
        return rng.uniform(self.lower, self.upper, size=(n, self.dof))


def _joint(tree: KinematicTree, name: str, where: object) -> int:
    try:
        return tree.joint_index(name)
    except DualasmError as exc:
        raise DualasmError(f"{where}: {exc}") from None
