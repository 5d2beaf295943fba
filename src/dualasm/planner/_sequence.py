"""From step choices to motion: for each step, the holding arm fetches the base (step 1) or
moves the sub-assembly under the gravity constraint (later steps) and the other arm fetches
the next part, inserts it, releases it and goes home. Segments follow one another, one arm
moving at a time."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from ..collision import Attachment, ConvexSet, FastChecker, Obstacle, SphereModel
from ..collision._fast import gripper_links
from ..collision._hand import OPEN_MARGIN
from ..geometry._se3 import Array, invert
from ..gravity import HeldGravity
from ..motion import ArmCheck, PathResult, RrtConfig, linear_move, ompl_plan, rrt_connect, shortcut
from ..motion._rrt import edge_states
from ..robot import Robot
from ..task import Task
from ._regrasp import Hop
from ._select import APPROACH, RISE, StepChoice

#: How far the hand lifts a part off the table [m].
LIFT = 0.05


@dataclass(frozen=True, eq=False)
class Segment:
    name: str
    step: int
    kind: str
    q: Array = field(repr=False)
    """``(m, dof)`` waypoints (planned joint vector)."""
    attached: dict = field(repr=False)
    """Per arm: part name -> ``T_tcp_part``, as the segment starts (and stays)."""
    gravity: dict | None = None
    opening: dict = field(default_factory=dict)
    """Per arm, the jaw opening [m] through the segment."""


class PlanFailure(Exception):
    """A motion that could not be planned (an expected failure: the planner reports it)."""

    def __init__(self, message: str, step: int, arm: str, kind: str):
        super().__init__(message)
        self.step, self.arm, self.kind = step, arm, kind


class Sequencer:
    def __init__(
        self,
        task: Task,
        robot: Robot,
        model: SphereModel,
        rng: np.random.Generator,
        rrt: RrtConfig | None = None,
        *,
        planner: str = "dualasm",
        deadline: float = math.inf,
    ):
        """``planner``: ``"dualasm"`` (our RRT-Connect) or an OMPL planner's name (see
        :data:`dualasm.motion.PLANNERS`); no motion is planned past ``deadline``
        (``time.perf_counter()``)."""
        self.task, self.robot, self.model, self.rng = task, robot, model, rng
        self.rrt = rrt or RrtConfig()
        self.planner, self.deadline = planner, deadline
        self.q = robot.home.copy()
        self.attached: dict[str, dict[str, Array]] = {"left": {}, "right": {}}
        self.opening = {side: robot.arm(side).gripper.stroke for side in ("left", "right")}
        h = robot.config.table.height
        self.on_table = {p.name: task.T_world_start(p.name, h) for p in task.parts}
        self.segments: list[Segment] = []
        self.seconds: dict[int, dict[str, float]] = {}
        """Per step: seconds in ``rrt`` (motion planning), ``smooth`` (shortcuts) and ``linear``
        (straight moves)."""

    def _spent(self, step: int, kind: str, t: float) -> float:
        """Add the time since ``t`` to ``kind`` of ``step``; returns now."""
        now = time.perf_counter()
        per = self.seconds.setdefault(step, {"rrt": 0.0, "smooth": 0.0, "linear": 0.0})
        per[kind] += now - t
        return now

    def _fail(self, step: int, arm: str, kind: str, reason: str) -> PlanFailure:
        return PlanFailure(f"step {step}: {arm} arm {kind}: {reason}", step, arm, kind)

    # -- scene -----------------------------------------------------------------------------
    def _checker(self, skip_loads: tuple[str, ...] = (), skip_links: tuple[int, ...] = ()) -> FastChecker:
        """The scene for a motion: the table, the parts lying on it and the parts the hands carry
        (but ``skip_loads``); ``skip_links`` are left out of the check."""
        obstacles = [Obstacle.table(self.robot.config.table)]
        obstacles += [Obstacle.part(self.task.part(n).part, T, n) for n, T in self.on_table.items()]
        loads = [
            Attachment(side, self.task.part(n).part, T)
            for side, parts in self.attached.items()
            for n, T in parts.items()
            if n not in skip_loads
        ]
        return FastChecker(
            self.robot, self.model, obstacles, loads, skip_links=skip_links, opening=self.opening
        )

    def _record(self, name: str, step: int, kind: str, path: Array, gravity: dict | None = None) -> None:
        attached = {s: {n: T.copy() for n, T in parts.items()} for s, parts in self.attached.items()}
        self.segments.append(Segment(name, step, kind, path, attached, gravity, dict(self.opening)))
        self.q = path[-1].copy()

    # -- motions ---------------------------------------------------------------------------
    def transit(
        self,
        arm: str,
        q_goal: Array,
        step: int,
        kind: str,
        gravity: HeldGravity | None = None,
    ) -> None:
        t = time.perf_counter()
        remaining = self.deadline - t
        if remaining <= 0:
            raise self._fail(step, arm, kind, "out of time")
        check = ArmCheck(self._checker(), arm, self.q, gravity)
        cols = self.robot.arm_columns[arm]
        config = replace(self.rrt, time_limit=min(self.rrt.time_limit, remaining))
        start, goal = self.q[cols], q_goal[cols]
        if not np.any(check(edge_states(start, goal, self.rrt.resolution))):
            path = np.stack([start, goal])  # the straight joint-space edge is free
            self._spent(step, "rrt", t)
        else:
            r = self._plan(start, goal, check, config, gravity)
            t = self._spent(step, "rrt", t)
            if not r.solved:
                raise self._fail(step, arm, kind, r.reason)
            path = shortcut(r.path, check=check, rng=self.rng, resolution=self.rrt.resolution)
            self._spent(step, "smooth", t)
        self._record(_name(step, arm, kind), step, kind, check.full(path), self._gravity_info(gravity))

    def _plan(self, start: Array, goal: Array, check: ArmCheck, config: RrtConfig, gravity) -> PathResult:
        """A path by the configured planner (ours with the gravity projection, or OMPL's)."""
        if self.planner == "dualasm":
            project = gravity.project if gravity is not None else None
            return rrt_connect(
                start, goal, check=check, sample=check.sample, rng=self.rng, config=config, project=project
            )
        seed = int(self.rng.integers(2**31))
        return ompl_plan(
            start,
            goal,
            check=check,
            lower=check.lower,
            upper=check.upper,
            seed=seed,
            config=config,
            planner=self.planner,
        )

    def _gravity_info(self, gravity: HeldGravity | None) -> dict | None:
        if gravity is None:
            return None
        return {
            "frame_part": self.task.base.name,
            "removal": gravity.removals.tolist(),
            "threshold_deg": np.degrees(np.arccos(gravity.cos)).tolist(),
        }

    def _hand_scene(self, arm: str, skip_loads: tuple[str, ...]) -> ConvexSet:
        """Everything the moving hand can touch, as convex pieces in the world: the table, the
        parts on it and the parts the other hand carries (where they are now)."""
        pieces = list(Obstacle.table(self.robot.config.table).pieces)
        for n, T in self.on_table.items():
            pieces += Obstacle.part(self.task.part(n).part, T).pieces
        other = "right" if arm == "left" else "left"
        T_tcp = self.tcp(other)
        for n, T in self.attached[other].items():
            if n not in skip_loads:
                pieces += Obstacle.part(self.task.part(n).part, T_tcp @ T).pieces
        return ConvexSet(pieces)

    def line(
        self,
        arm: str,
        T_goal: Array,
        step: int,
        kind: str,
        skip_loads: tuple[str, ...] = (),
        precise: bool = False,
    ) -> None:
        """A straight move near contact: the moving gripper (palm, open fingers) is checked as
        boxes against the pieces it can touch, and against the robot by the fast checker, as is
        the rest of the robot against everything."""
        t = time.perf_counter()
        checker = self._checker(skip_loads, tuple(sorted(gripper_links(self.robot, arm))))
        hand = (self.robot.arm(arm).gripper, self._hand_scene(arm, skip_loads), self.opening[arm])
        check = ArmCheck(checker, arm, self.q, hand=hand)
        r = linear_move(self.robot, arm, self.q, T_goal, rng=self.rng, check=check, precise_end=precise)
        self._spent(step, "linear", t)
        if not r.solved:
            raise self._fail(step, arm, kind, r.reason)
        self._record(_name(step, arm, kind), step, kind, check.full(r.path))

    def still(self, arm: str, step: int, kind: str) -> None:
        """Grasp or release: the hand closes or opens, the joints stay."""
        self._record(_name(step, arm, kind), step, kind, np.stack([self.q, self.q]))

    def tcp(self, arm: str) -> Array:
        return self.robot.tcp(self.q, arm)[0]

    # -- a hand sets a part down on another face -------------------------------------------------
    def regrasp(self, hop: Hop, T_part_tcp: Array, width: float) -> None:
        """Pick the part (transit, approach, grasp, lift), carry it above its new pose, set it
        down (``regrasp``), release and back off along the approach (steps numbered 0)."""
        self.fetch(hop.arm, hop.part, T_part_tcp, width, hop.q_pre_pick, 0)
        self.transit(hop.arm, hop.q_above, 0, "transfer")
        T_down = self.tcp(hop.arm)
        T_down[2, 3] -= LIFT
        self.line(hop.arm, T_down, 0, "regrasp", skip_loads=(hop.part,))  # it meets the table
        self.still(hop.arm, 0, "release")
        self.on_table[hop.part] = self.tcp(hop.arm) @ self.attached[hop.arm].pop(hop.part)
        self.opening[hop.arm] = width + 2 * OPEN_MARGIN
        T_back = self.tcp(hop.arm)
        T_back[:3, 3] -= T_back[:3, 0] * APPROACH
        T_back[2, 3] += RISE
        self.line(hop.arm, T_back, 0, "retreat")

    # -- a hand fetches a part ---------------------------------------------------------------
    def fetch(
        self, arm: str, name: str, T_part_tcp: Array, width: float, q_standoff: Array, step: int
    ) -> None:
        """Transit to the stand-off, approach (jaws ``OPEN_MARGIN`` off the part's ``width``
        [m] on each side), grasp (the jaws close between this segment and the next), lift."""
        T_grasp = self.on_table[name] @ T_part_tcp
        self.opening[arm] = width + 2 * OPEN_MARGIN
        self.transit(arm, q_standoff, step, "transit")
        self.line(arm, T_grasp, step, "approach")
        self.still(arm, step, "grasp")
        self.attached[arm][name] = invert(self.tcp(arm)) @ self.on_table.pop(name)  # no jump
        self.opening[arm] = width
        T_lift = self.tcp(arm)
        T_lift[2, 3] += LIFT
        self.line(arm, T_lift, step, "lift", skip_loads=(name,))


def _name(step: int, arm: str, kind: str) -> str:
    return f"{'regrasp' if step == 0 else f'step{step}'}/{arm}/{kind}"


def build_segments(
    task: Task,
    robot: Robot,
    model: SphereModel,
    choices: list[StepChoice],
    grasps: dict,
    rng: np.random.Generator,
    rrt: RrtConfig | None = None,
    *,
    gravity: bool = True,
    planner: str = "dualasm",
    deadline: float = math.inf,
    hops: tuple[Hop, ...] = (),
) -> Sequencer:
    """Segments for solved step choices; raises :class:`PlanFailure` with a reason when a
    motion cannot be planned. ``grasps`` maps part names to the flipped-extended grasp sets.
    Without ``gravity`` the holding arm moves the sub-assembly unconstrained. The ``hops``
    (regrasps) come first."""
    seq = Sequencer(task, robot, model, rng, rrt, planner=planner, deadline=deadline)
    for hop in hops:
        seq.regrasp(hop, grasps[hop.part].T_part_tcp[hop.grasp], float(grasps[hop.part].width[hop.grasp]))
    base = task.base.name
    holder = choices[0].holding_arm
    adder = "right" if holder == "left" else "left"
    for c in choices:
        step = task.steps[c.step - 1]
        if c.step == 1:
            g = grasps[base]
            seq.fetch(holder, base, g.T_part_tcp[c.hold_grasp], float(g.width[c.hold_grasp]), c.q_pre_hold, 1)
            seq.transit(holder, c.q_assembly, 1, "transfer")
        else:
            placed = task.steps[: c.step - 1]
            held = HeldGravity(
                robot,
                holder,
                seq.attached[holder][base],
                np.array([s.removal for s in placed]),
                np.array([s.threshold_deg for s in placed]),
                q_base=seq.q,
            )
            seq.transit(holder, c.q_assembly, c.step, "transfer", gravity=held if gravity else None)
        g = grasps[step.part]
        seq.fetch(
            adder, step.part, g.T_part_tcp[c.add_grasp], float(g.width[c.add_grasp]), c.q_pre_add, c.step
        )
        seq.transit(adder, c.q_assembly, c.step, "transfer")
        # the part seated at its assembled pose on the sub-assembly as the holding hand holds it
        T_seat = seq.tcp(holder) @ seq.attached[holder][base] @ task.T_asm_part(step.part)
        T_ins = T_seat @ invert(seq.attached[adder][step.part])
        seq.line(adder, T_ins, c.step, "insert", skip_loads=(step.part,), precise=True)  # contact allowed
        seq.still(adder, c.step, "release")
        T_world_part = seq.tcp(adder) @ seq.attached[adder].pop(step.part)
        seq.attached[holder][step.part] = invert(seq.tcp(holder)) @ T_world_part
        seq.opening[adder] = float(g.width[c.add_grasp]) + 2 * OPEN_MARGIN
        T_back = seq.tcp(adder)
        T_back[:3, 3] += c.T_world_asm[:3, :3] @ step.removal * step.insert_distance
        seq.line(adder, T_back, c.step, "retreat", skip_loads=(step.part,))
        seq.transit(adder, robot.home, c.step, "transit")
    return seq
