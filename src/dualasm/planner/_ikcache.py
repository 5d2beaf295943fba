"""IK of grasps at assembly poses, kept across the search's backtracks and rounds: the targets
of a (arm, key) do not change, so each grasp is solved once."""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from ..geometry import Array
from ..grasps import GraspSet
from ..robot import IkConfig, Robot, solve_ik


class Solved(NamedTuple):
    success: np.ndarray
    """``(n,) bool``"""
    q: Array
    """``(n, dof)``"""


class IkCache:
    """Per (arm, key): every grasp of the set solved so far, its success and configuration."""

    def __init__(self) -> None:
        self._entries: dict[tuple, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}

    def solve(
        self,
        robot: Robot,
        arm: str,
        key: tuple,
        grasps: GraspSet,
        idx: np.ndarray,
        targets: Callable[[np.ndarray], Array],
        rng: np.random.Generator,
        *,
        config: IkConfig,
        seed: Callable[[np.ndarray], Array] | None = None,
    ) -> Solved:
        """Success and configurations for grasps ``idx`` of the set ``grasps``; ``targets(g)``
        gives the TCP poses of grasps ``g`` not solved yet, ``seed(g)`` (optional) their seeds;
        ``config`` must stay the same for a key."""
        n = len(grasps)
        done, ok, q = self._entries.setdefault(
            (arm, *key), (np.zeros(n, dtype=bool), np.zeros(n, dtype=bool), np.zeros((n, robot.dof)))
        )
        todo = np.unique(idx[~done[idx]])
        if len(todo):
            res = solve_ik(
                robot, arm, targets(todo), rng=rng, seed=None if seed is None else seed(todo), config=config
            )
            ok[todo], q[todo], done[todo] = res.success, res.q, True
        return Solved(ok[idx], q[idx])

    def q(self, arm: str, key: tuple, idx: np.ndarray) -> Array:
        return self._entries[(arm, *key)][2][idx]
