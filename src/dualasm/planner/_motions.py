"""The motions of one arm from a :class:`WorldState`: planned transits (straight when the joint
edge is free, else RRT-Connect or an OMPL planner, then shortcuts), straight Cartesian moves
near contact, and still segments (the jaws close or open). Each returns a :class:`Motion`."""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import replace

import numpy as np

from ..collision import Attachment, ConvexSet, FastChecker, Obstacle, SphereModel, gripper_links
from ..geometry import Array
from ..gravity import HeldGravity
from ..motion import (
    ArmCheck,
    LineConfig,
    PathResult,
    edge_states,
    linear_move,
    ompl_plan,
    rrt_connect,
    shortcut,
)
from ..plan import Gravity, Kind, Segment
from ..robot import Robot
from ..task import Task
from ._config import SequenceConfig
from ._context import other_arm
from ._state import Motion, WorldState

#: One link of a sequence: a motion from a state, or a change of the state itself.
Move = Callable[[WorldState], Motion | WorldState]


def chain(state: WorldState, moves: Sequence[Move]) -> Motion:
    """Run ``moves`` one after another from ``state``; the segments of all, or the first
    failure (with the segments before it)."""
    segments: list[Segment] = []
    for move in moves:
        out = move(state)
        if isinstance(out, WorldState):
            state = out
            continue
        segments += out.segments
        if not out.solved:
            return replace(out, segments=tuple(segments), state=state)
        state = out.state
    return Motion("solved", "", tuple(segments), state)


def segment_name(step: int, arm: str, kind: Kind) -> str:
    return f"{'regrasp' if step == 0 else f'step{step}'}/{arm}/{kind}"


class Mover:
    """Plans motions of one arm at a time in the scene a state describes. Keeps the seconds spent
    per step in ``rrt`` (motion planning), ``smooth`` (shortcuts) and ``linear`` (straight moves)."""

    def __init__(
        self,
        task: Task,
        robot: Robot,
        model: SphereModel,
        config: SequenceConfig,
        rng: np.random.Generator,
        deadline: float = math.inf,
    ):
        self.task, self.robot, self.model, self.config, self.rng = task, robot, model, config, rng
        self.deadline = deadline
        self.seconds: dict[int, dict[str, float]] = {}
        self._bare: dict[tuple[int, ...], FastChecker] = {}

    def _stream(self) -> np.random.Generator:
        """A stream of its own for each query: a motion does not change with the numbers the
        motions before it drew."""
        return self.rng.spawn(1)[0]

    def _spent(self, step: int, kind: str, t: float) -> float:
        now = time.perf_counter()
        per = self.seconds.setdefault(step, {"rrt": 0.0, "smooth": 0.0, "linear": 0.0})
        per[kind] += now - t
        return now

    def _done(
        self, state: WorldState, arm: str, step: int, kind: Kind, path: Array, gravity: Gravity | None = None
    ) -> Motion:
        name = segment_name(step, arm, kind)
        segment = Segment(name, step, kind, arm, path, state.attached, dict(state.opening), gravity)
        return Motion("solved", "", (segment,), state.moved_to(path[-1]), step, arm, kind)

    def _failed(self, state: WorldState, arm: str, step: int, kind: Kind, reason: str) -> Motion:
        return Motion("failed", f"step {step}: {arm} arm {kind}: {reason}", (), state, step, arm, kind)

    # -- the scene -----------------------------------------------------------------------------
    def checker(
        self, state: WorldState, skip_loads: tuple[str, ...] = (), skip_links: Sequence[int] = ()
    ) -> FastChecker:
        """The table, the parts lying on it and the parts the hands carry (but ``skip_loads``,
        carried or lying)."""
        part = lambda n: self.task.part(n).part  # noqa: E731
        obstacles = [Obstacle.table(self.robot.config.table)]
        obstacles += [Obstacle.part(part(n), T, n) for n, T in state.on_table.items() if n not in skip_loads]
        loads = [
            Attachment(side, part(n), T)
            for side, parts in state.attached.items()
            for n, T in parts.items()
            if n not in skip_loads
        ]
        key = tuple(skip_links)
        if key not in self._bare:  # the robot's tables, built once per set of skipped links
            self._bare[key] = FastChecker(self.robot, self.model, skip_links=key)
        return self._bare[key].with_scene(obstacles, loads, opening=state.opening)

    def hand_scene(self, state: WorldState, arm: str, skip_loads: tuple[str, ...]) -> ConvexSet:
        """Everything the moving hand can touch, as convex pieces in the world: the table, the
        parts on it and the parts the other hand carries (where they are now)."""
        pieces = list(Obstacle.table(self.robot.config.table).pieces)
        for n, T in state.on_table.items():
            if n not in skip_loads:
                pieces += Obstacle.part(self.task.part(n).part, T).pieces
        other = other_arm(arm)
        T_tcp = state.tcp(self.robot, other)
        for n, T in state.attached[other].items():
            if n not in skip_loads:
                pieces += Obstacle.part(self.task.part(n).part, T_tcp @ T).pieces
        return ConvexSet(pieces)

    # -- motions -------------------------------------------------------------------------------
    def transit(
        self,
        state: WorldState,
        arm: str,
        q_goal: Array,
        step: int,
        kind: Kind,
        gravity: HeldGravity | None = None,
    ) -> Motion:
        """A free-space motion of ``arm`` to ``q_goal`` (its columns), under ``gravity`` if given.
        Where the fast checker's spheres refuse its start or its goal and coal clears both, coal
        confirms every state the spheres refuse along it (they call some free states colliding)."""
        t = time.perf_counter()
        remaining = self.deadline - t
        if remaining <= 0:
            return self._failed(state, arm, step, kind, "out of time")
        check = ArmCheck(self.checker(state), arm, state.q, gravity)
        cols = self.robot.arm_columns[arm]
        rrt = self.config.rrt
        start, goal = state.q[cols], q_goal[cols]
        ends = np.stack([start, goal])
        if np.any(check(ends)):  # the spheres may refuse an end coal clears: then coal confirms
            confirmed = ArmCheck(self.checker(state), arm, state.q, gravity, confirm=True)
            if not np.any(confirmed(ends)):
                check = confirmed
        if not np.any(check(edge_states(start, goal, rrt.resolution))):
            path = np.stack([start, goal])  # the straight joint-space edge is free
            self._spent(step, "rrt", t)
        else:
            r = self._plan(start, goal, check, min(rrt.time_limit, remaining), gravity)
            t = self._spent(step, "rrt", t)
            if not r.solved:
                return self._failed(state, arm, step, kind, r.reason)
            smooth = self.config.smooth
            path = shortcut(
                r.path,
                check=check,
                rng=self._stream(),
                resolution=rrt.resolution,
                attempts=smooth.attempts,
                patience=smooth.patience,
            )
            self._spent(step, "smooth", t)
        return self._done(state, arm, step, kind, check.full(path), self._gravity_info(gravity))

    def _plan(self, start: Array, goal: Array, check: ArmCheck, time_limit: float, gravity) -> PathResult:
        """A path by the configured planner (ours with the gravity projection, or OMPL's)."""
        config = replace(self.config.rrt, time_limit=time_limit)
        if self.config.planner == "dualasm":
            project = gravity.project if gravity is not None else None
            return rrt_connect(
                start,
                goal,
                check=check,
                sample=check.sample,
                rng=self._stream(),
                config=config,
                project=project,
            )
        seed = int(self._stream().integers(2**31))
        return ompl_plan(
            start,
            goal,
            check=check,
            lower=check.lower,
            upper=check.upper,
            seed=seed,
            config=config,
            planner=self.config.planner,
        )

    def _gravity_info(self, gravity: HeldGravity | None) -> Gravity | None:
        if gravity is None:
            return None
        threshold_deg = np.degrees(np.arccos(gravity.cos))
        return Gravity(self.task.base.name, gravity.removals.copy(), threshold_deg, tuple(gravity.parts))

    def line(
        self,
        state: WorldState,
        arm: str,
        T_goal: Array,
        step: int,
        kind: Kind,
        skip_loads: tuple[str, ...] = (),
        precise: bool = False,
    ) -> Motion:
        """A straight move near contact: the moving gripper (palm, open fingers) is checked as
        boxes against the pieces it can touch, and against the robot by the fast checker, as is
        the rest of the robot against everything; ``precise`` ends it to the seating tolerance."""
        t = time.perf_counter()
        checker = self.checker(state, skip_loads, tuple(sorted(gripper_links(self.robot, arm))))
        hand = (self.robot.arm(arm).gripper, self.hand_scene(state, arm, skip_loads), state.opening[arm])
        check = ArmCheck(checker, arm, state.q, hand=hand, confirm=True)
        r = linear_move(
            self.robot,
            arm,
            state.q,
            T_goal,
            rng=self._stream(),
            check=check,
            config=LineConfig(self.config.line_step, self.config.max_joint_jump, precise_end=precise),
        )
        self._spent(step, "linear", t)
        if not r.solved:
            return self._failed(state, arm, step, kind, r.reason)
        return self._done(state, arm, step, kind, check.full(r.path))

    def still(self, state: WorldState, arm: str, step: int, kind: Kind) -> Motion:
        """Grasp or release: the hand closes or opens, the joints stay."""
        return self._done(state, arm, step, kind, np.stack([state.q, state.q]))
