"""State checks for one arm moving in a scene: joint limits, collisions (the fast checker),
and optionally the gravity constraint of what it holds. Codes as ``rrt_connect`` expects."""

from __future__ import annotations

import numpy as np

from ..collision import FastChecker, exact_hands_free, hands_free
from ..geometry import Array
from ..gravity import HeldGravity


class ArmCheck:
    """``check(qa (n, dof_arm)) -> (n,)`` codes: 0 valid, 1 limits, 2 collision, 3 gravity."""

    causes = ("limits", "collision", "gravity")

    def __init__(
        self,
        checker: FastChecker,
        side: str,
        q_base: Array,
        gravity: HeldGravity | None = None,
        hand: tuple | None = None,
    ):
        """``hand = (gripper, ConvexSet, opening)``: also check the moving hand's palm and
        fingers, as boxes with the jaws ``opening`` [m] apart, against those convex pieces
        (world frame); for motions near contact, where the hand's links are left out of
        ``checker`` (its spheres are too coarse there). What the boxes' separating axes call
        colliding is asked of coal again: near contact they miss edge-edge separations."""
        self.checker, self.gravity, self.hand, self.side = checker, gravity, hand, side
        robot = checker.robot
        self.columns = robot.arm_columns[side]
        self.q_base = np.asarray(q_base, dtype=float)
        self.lower, self.upper = robot.lower[self.columns], robot.upper[self.columns]

    def full(self, qa: Array) -> Array:
        q = np.tile(self.q_base, (len(qa), 1))
        q[:, self.columns] = qa
        return q

    def __call__(self, qa: Array) -> np.ndarray:
        qa = np.atleast_2d(np.asarray(qa, dtype=float))
        codes = np.zeros(len(qa), dtype=np.int8)
        codes[np.any((qa < self.lower) | (qa > self.upper), axis=1)] = 1
        todo = np.flatnonzero(codes == 0)
        if self.gravity is not None and len(todo):
            bad = ~self.gravity.ok(qa[todo])
            codes[todo[bad]] = 3
            todo = todo[~bad]
        if len(todo):
            bad = ~self.checker.collision_free(self.full(qa[todo]))
            codes[todo[bad]] = 2
            todo = todo[~bad]
        if self.hand is not None and len(todo):
            gripper, pieces, opening = self.hand
            T = self.checker.robot.tcp(self.full(qa[todo]), self.side)
            free = hands_free(gripper, T, np.full(len(T), opening), pieces, open_margin=0.0)[0]
            if not free.all():  # separating axes miss some edge-edge cases near contact: ask coal
                free[~free] = exact_hands_free(gripper, T[~free], opening, pieces.pieces, open_margin=0.0)
            codes[todo[~free]] = 2
        return codes

    def sample(self, rng: np.random.Generator) -> Array:
        return rng.uniform(self.lower, self.upper)
