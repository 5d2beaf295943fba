"""IK of grasps at assembly poses, kept across the search's backtracks and rounds: the targets
of a (arm, key) do not change, so each grasp is solved once (many keys in one batched call)."""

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
    """Per (arm, key): every grasp of the set solved so far, its success and configuration, on
    ``robot``."""

    def __init__(self, robot: Robot) -> None:
        self.robot = robot
        self._entries: dict[tuple, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}

    def solve_many(
        self,
        arm: str,
        keys: list[tuple],
        grasps: GraspSet,
        idx: np.ndarray | list[np.ndarray],
        targets: Callable[[int, np.ndarray], Array],
        rng: np.random.Generator,
        *,
        config: IkConfig,
        seed: Callable[[int, np.ndarray], Array] | None = None,
    ) -> None:
        """What :meth:`solve` would do for each key of ``keys`` (grasps ``idx``, or ``idx[k]``
        under ``keys[k]``), in one batched call: ``targets(k, g)`` and ``seed(k, g)`` give the
        poses and seeds of grasps ``g`` under ``keys[k]``."""
        n, robot = len(grasps), self.robot
        todo = []
        for k, key in enumerate(keys):
            done, _, _ = self._entries.setdefault(
                (arm, *key), (np.zeros(n, dtype=bool), np.zeros(n, dtype=bool), np.zeros((n, robot.dof)))
            )
            mine = idx[k] if isinstance(idx, list) else idx
            g = np.unique(mine[~done[mine]])
            if len(g):
                todo.append((k, g))
        if not todo:
            return
        T = np.concatenate([targets(k, g) for k, g in todo])
        seeds = None if seed is None else np.concatenate([seed(k, g) for k, g in todo])
        res = solve_ik(robot, arm, T, rng=rng, seed=seeds, config=config)
        start = 0
        for k, g in todo:
            done, ok, q = self._entries[(arm, *keys[k])]
            rows = slice(start, start + len(g))
            ok[g], q[g], done[g] = res.success[rows], res.q[rows], True
            start += len(g)

    def result(self, arm: str, key: tuple, idx: np.ndarray) -> Solved:
        """What is known of grasps ``idx`` under ``key``: a grasp not solved (or a key never
        asked for) counts as failed."""
        entry = self._entries.get((arm, *key))
        if entry is None:
            return Solved(np.zeros(len(idx), dtype=bool), np.zeros((len(idx), self.robot.dof)))
        done, ok, q = entry
        return Solved(ok[idx] & done[idx], q[idx])

    def q(self, arm: str, key: tuple, idx: np.ndarray) -> Array:
        return self._entries[(arm, *key)][2][idx]
