"""State checks for one arm moving in a scene: joint limits, collisions (the fast checker; for
a straight move, what it calls colliding asked of coal again), and optionally the gravity
constraint of what it holds. Codes as ``rrt_connect`` expects."""

from __future__ import annotations

import numpy as np

from ..collision import ExactChecker, FastChecker, exact_hands_free, hands_free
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
        confirm: bool = False,
    ):
        """``hand = (gripper, ConvexSet, opening)``: also check the moving hand's palm and
        fingers, as boxes with the jaws ``opening`` [m] apart, against those convex pieces
        (world frame); for motions near contact, where the hand's links are left out of
        ``checker`` (its spheres are too coarse there). What the boxes' separating axes call
        colliding is asked of coal again: near contact they miss edge-edge separations.
        ``confirm``: so is what ``checker`` calls colliding (its spheres call some free
        configurations colliding), with every link, against the parts' convex pieces and their
        meshes both: for a straight move, where a waypoint wrongly refused fails the move."""
        self.checker, self.gravity, self.hand, self.side = checker, gravity, hand, side
        self.confirm = confirm
        self._exact: list[ExactChecker] = []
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
            if self.confirm and bad.any():
                bad[bad] = ~self._exact_free(self.full(qa[todo[bad]]))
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

    def _exact_free(self, q: Array) -> np.ndarray:
        """``(n,) bool``: no contact by coal at ``q``, with the checker's scene, jaws and loads."""
        c = self.checker
        if not self._exact:
            self._exact = [
                ExactChecker(c.robot, c.model, c.obstacles, c.loads, surfaces=s, opening=c.opening)
                for s in (False, True)
            ]
        free = np.ones(len(q), dtype=bool)
        for exact in self._exact:
            free[free] = exact.collision_free(q[free])
        return free

    def sample(self, rng: np.random.Generator) -> Array:
        return rng.uniform(self.lower, self.upper)
