"""The planner end to end: G-A spaces, step choices with backtracking, regrasps, motions,
timing. A round chooses every step, then plans the motions; a motion that fails excludes what
it was planned for and the next round chooses again."""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from dataclasses import replace

import numpy as np

from ..collision import SphereModel
from ..errors import DualasmError
from ..plan import PROCESSES, Plan, PlanCounts, PlanStats, PlanStep, Segment, plan_parts
from ..precedence import unseatable, with_free_cones, with_inferred_removals
from ..robot import ARMS, Robot
from ..space import GASpace
from ..task import Task, check_on_table
from ._config import PlanConfig
from ._context import Setting
from ._ikcache import IkCache
from ._motions import Mover
from ._put_down import select_put_down
from ._regrasp import Hop, plan_regrasps
from ._select import Exclusions, Memory, StepChoice, select_all
from ._sequence import build_segments
from ._start import check_clear_of_robot
from ._state import Motion, WorldState
from ._table import TABLE, relocated, select_on_table, take_up
from ._timing import steadied, timed_segments
from ._together import together

log = logging.getLogger(__name__)

#: A judge of a whole plan (for example a physics replay): ``None`` when it accepts the plan, else
#: the step whose choice it rejects and why.
Judge = Callable[[Plan], "tuple[int, str] | None"]


class _Tally:
    """Seconds per process (step 1 and regrasps, later steps) and counts of one plan."""

    def __init__(self) -> None:
        self.t0 = time.perf_counter()
        self.first: dict[str, float] = dict.fromkeys(PROCESSES, 0.0)
        self.rest: dict[str, float] = dict.fromkeys(PROCESSES, 0.0)
        self.counts = PlanCounts()

    def count(self, **more) -> None:
        self.counts = replace(self.counts, **more)

    def choice(self, c: StepChoice) -> None:  # every step choice made, kept or not
        per = self.first if c.step == 1 else self.rest
        per["cd"] += c.seconds.get("cd", 0.0)
        per["ik"] += c.seconds.get("ik", 0.0)
        n = self.counts
        self.count(
            poses_screened=n.poses_screened + c.counts.poses_screened,
            poses_tried=n.poses_tried + c.counts.poses_tried,
            pairs_tried=n.pairs_tried + c.counts.pairs_tried,
        )

    def motions(self, seconds: dict[int, dict[str, float]]) -> None:
        for step, per in seconds.items():
            for k, v in per.items():
                (self.first if step <= 1 else self.rest)[k] += v  # regrasps (step 0) come before step 1

    def stats(self) -> PlanStats:
        return PlanStats(time.perf_counter() - self.t0, dict(self.first), dict(self.rest), self.counts)


def plan_of(
    task: Task,
    robot: Robot,
    seed: int,
    config: PlanConfig,
    choices: list[StepChoice],
    segments: list[Segment],
    stats: PlanStats,
    reason: str = "",
) -> Plan:
    """The :class:`Plan` of ``choices`` and timed ``segments`` (none: it failed for ``reason``)."""
    names = [p.name for p in task.parts]
    steps = []
    for c in choices:
        if c.chosen is None:
            continue
        s = task.steps[c.step - 1]
        ch = c.chosen
        table = c.on_table
        steps.append(
            PlanStep(
                s.index,
                s.part,
                tuple(names[: names.index(s.part)]),
                c.holding_arm,
                ch.T_world_asm,
                s.removal[None],
                s.threshold_deg,
                None if table else ch.pose,
                None if table else ch.hold_grasp,
                ch.add_grasp,
                c.counts,
                on_table=table,
                put_down=c.put_down,
            )
        )
    h = robot.config.table.height
    status = "solved" if segments else "failed"
    parts = plan_parts(task, h)
    return Plan(
        task,
        robot,
        seed,
        status,
        reason,
        tuple(steps),
        tuple(segments),
        parts,
        h,
        config.max_joint_step,
        stats,
    )


def plan_task(
    task: Task,
    robot: Robot,
    *,
    seed: int = 0,
    config: PlanConfig | None = None,
    progress: Callable[[str], None] | None = None,
    judge: Judge | None = None,
) -> Plan:
    """Plan ``task`` on ``robot``; a plan that fails still comes back, with ``status`` and
    ``reason``. ``config``: the settings (default: the defaults with the assembly-space settings
    the task needs, ``PlanConfig().for_task(task)``). ``progress(text)`` hears what the planner is
    doing. ``judge`` is asked about every plan whose motions succeed; a rejection excludes the
    rejected step's choice (its pose and grasp pair), like a failed motion, and the search goes
    on."""
    say = progress or (lambda _text: None)
    task = _ready(task, robot, say)
    config = config or PlanConfig().for_task(task)
    # independent streams: the choices, the regrasps and the motions
    select_rng, regrasp_rng, motion_rng, table_rng = np.random.default_rng(seed).spawn(4)
    tally = _Tally()
    deadline = tally.t0 + config.time_limit
    unseated = unseatable(task)  # no assembly pose could keep some step's loose parts seated
    if unseated and not config.table:
        return plan_of(task, robot, seed, config, [], [], tally.stats(), unseated[0])
    setting, model = _setting(task, robot, config, tally, say)
    mover = Mover(task, robot, model, config.sequence, motion_rng, deadline)

    def solved(choices: list[StepChoice], motion: Motion) -> Plan:
        say("timing the path")
        timed = timed_segments(motion, robot, config)
        plan = steadied(plan_of(task, robot, seed, config, choices, timed, tally.stats()))
        return steadied(together(plan, robot, model)) if config.both_arms else plan

    def accept(choices: list[StepChoice], motion: Motion) -> tuple[int, str] | None:
        if judge is None:
            return None
        say("judging the plan")
        return judge(solved(choices, motion))

    search = _Search(setting, mover, config, (select_rng, regrasp_rng, table_rng), deadline, tally, say)
    if unseated:  # no hand can keep them seated: only the table may
        search.held_reason, search.on_table = unseated[0], True
    choices, motion, reason = search.run(accept)
    if motion is None:
        return plan_of(task, robot, seed, config, choices, [], tally.stats(), reason)
    tally.motions(mover.seconds)
    return solved(choices, motion)


def _ready(task: Task, robot: Robot, say) -> Task:
    """``task`` checked against the robot (bad input is an error, not a plan), its removal
    directions and free cones worked out from the meshes where it leaves them to them."""
    if task.pending:
        task = with_inferred_removals(task)  # the removal directions the file left to the meshes
    table = robot.config.table
    check_on_table(task, table.center, table.size, robot.config.name)
    check_clear_of_robot(task, robot)
    if task.cones and task.free is None:
        say("free cones of the placed parts (blocking graph)")
        task = with_free_cones(task)
    return task


def _setting(task: Task, robot: Robot, config: PlanConfig, tally: _Tally, say) -> tuple[Setting, SphereModel]:
    """The G-A space and the sphere model (timed as ``grasps``), and the scene at the start."""
    say("grasps and assembly poses (G-A space)")
    t = time.perf_counter()
    ga = GASpace.build(task, robot.arm("left").gripper, config.grasps, space_config=config.space)
    model = SphereModel.for_robot(robot)
    tally.first["grasps"] = time.perf_counter() - t
    setting = Setting.at_start(task, robot, model, ga, config.select, config.gravity)
    if any(p >= len(ga.assembly) for p in config.select.first_poses):
        raise DualasmError(
            f"first_poses {list(config.select.first_poses)}: the assembly space has {len(ga.assembly)} "
            f"poses, indices 0 to {len(ga.assembly) - 1}"
        )
    tally.count(
        grasps={n: len(g) for n, g in ga.grasps.items()},
        assembly_poses=len(ga.assembly),
        assembly_poses_per_step=tuple(len(setting.allowed_poses(s.index, limit=False)) for s in task.steps),
    )
    return setting, model


#: How a round of the search ends: the choices, the motion (``None``: the plan failed) and why.
Outcome = tuple[list[StepChoice], Motion | None, str]


class _Search:
    """Rounds of choice and motion, with what earlier rounds learnt: the exclusions, the IK and
    pose searches already done, the regrasps planned."""

    def __init__(
        self, setting: Setting, mover: Mover, config: PlanConfig, streams, deadline: float, tally, say
    ):
        self.setting, self.mover, self.config = setting, mover, config
        # the random streams of the choices, of the regrasps and of the table-held choices
        self.rng, self.regrasp_rng, self.table_rng = streams
        self.deadline, self.tally, self.say = deadline, tally, say
        self.start = WorldState.at_start(setting.task, setting.robot)
        self.hops: list[Hop] = []
        self.stuck: list[str] = []
        self.tried: set[str] = set()
        # the same IK targets come back in later rounds, and the same failed pose searches where
        # nothing they depend on changed
        self.exclude, self.memory = Exclusions(), Memory(IkCache(setting.robot), {})
        self.choices: list[StepChoice] = []
        self.reason = "no attempt"
        self.on_table = False
        """Every hand-held choice failed: the sub-assembly rests on the table (``held_reason``
        says why no hand could hold it)."""
        self.held_reason = ""
        self.held_choices: list[StepChoice] = []
        self.moved_base = False
        """The base was offered another spot for the table to hold it at (once)."""
        self.put_down = False
        """No hand could hold the sub-assembly for every step: it is set down and taken up again
        (``held_reason`` says why no hand could hold it throughout)."""

    def run(self, accept: Callable[[list[StepChoice], Motion], tuple[int, str] | None]) -> Outcome:
        """Rounds until one plans (``accept``: the judge of a plan whose motions succeed;
        ``None``: it holds, else the step it rejects and why), or the plan fails for good."""
        for attempt in range(self.config.attempts):
            done = self._round(attempt, accept)
            if done is not None:
                return done
        return self.choices, None, f"{self.reason} (after {self.config.attempts} rounds)"

    def _round(self, attempt: int, accept) -> Outcome | None:
        """One round of choice and motion: how the search ends, or ``None`` to choose again
        (``self.reason`` saying why this round failed)."""
        config, say, tally = self.config, self.say, self.tally
        tally.count(attempts=tally.counts.attempts + 1)
        if self.on_table:  # as an earlier round found: no hand holds it throughout
            return self._table_round(attempt, accept)
        if self.put_down:
            return self._put_down_round(attempt, accept, self.held_choices)
        say(f"choosing poses, grasps and IK (round {attempt + 1})")
        self.choices = choices = select_all(
            self.setting,
            rng=self.rng,
            exclude=self.exclude,
            deadline=self.deadline,
            spent=tally.choice,
            memory=self.memory,
        )
        blocked = choices[-1].blocked if choices else None
        if blocked is not None and blocked not in self.tried and self._regrasp(blocked):
            return None
        last = choices[-1] if choices else None
        if (
            last is not None
            and last.retry
            and attempt + 1 < config.attempts
            and time.perf_counter() < self.deadline
        ):
            return self._retry(attempt, accept, choices)
        if last is None or not last.solved:
            return self._not_held(attempt, accept, choices)
        return self._move(attempt, accept)

    def _retry(self, attempt: int, accept, choices: list[StepChoice]) -> Outcome | None:
        """Every pose failed but other IK restarts at the pick-ups may find what this round
        missed: in the first round a put-down first, where one is found; else choose again."""
        if self.config.put_down and attempt == 0:
            found = self._put_down_round(attempt, accept, choices, keep=False)
            if found is not None or self.put_down:
                return found
        self.reason = choices[-1].reason
        log.info("round %d: %s; choosing again", attempt + 1, self.reason)
        return None  # the pick-ups' IK restarts differ in the next round

    def _not_held(self, attempt: int, accept, choices: list[StepChoice]) -> Outcome | None:
        """No hand holds the sub-assembly for every step: a put-down, else the table."""
        if not self.config.put_down:
            return self._held_failed(attempt, accept, choices)
        last = choices[-1] if choices else None
        self.put_down, self.held_reason, self.held_choices = True, _unsolved(last, self.stuck), choices
        return self._put_down_round(attempt, accept, choices)

    def _held_failed(self, attempt: int, accept, choices: list[StepChoice]) -> Outcome | None:
        """No hand holds the sub-assembly for every step (with a put-down or without): the table
        holds it, or the plan fails."""
        last = choices[-1] if choices else None
        reason = self.held_reason or _unsolved(last, self.stuck)
        if not self.config.table:
            return choices, None, reason
        self.put_down, self.on_table, self.held_reason, self.held_choices = False, True, reason, choices
        return self._table_round(attempt, accept)

    def _put_down_round(
        self, attempt: int, accept, held: list[StepChoice], *, keep: bool = True
    ) -> Outcome | None:
        """A round in which a hand holds the sub-assembly for the first steps, sets it down and a
        hand takes it up again for the rest (no hand could hold it for every step). Where none is
        found: the table, or (not ``keep``) ``None`` and nothing changed."""
        self.say(
            f"no hand can hold the sub-assembly for every step: choosing a put-down (round {attempt + 1})"
        )
        choices, why = select_put_down(
            self.setting,
            rng=self.rng,
            arms=ARMS if self.setting.task.holding_arm is None else (self.setting.task.holding_arm,),
            exclude=self.exclude,
            deadline=self.deadline,
            spent=self.tally.choice,
            memory=self.memory,
        )
        if not choices:
            if not keep:
                return None
            self.held_reason = f"{self.held_reason}; with a put-down: {why}"
            return self._held_failed(attempt, accept, held)
        self.put_down, self.held_choices, self.choices = True, held, choices
        self.held_reason = self.held_reason or _unsolved(held[-1] if held else None, self.stuck)
        self.tally.count(put_down=self.held_reason)
        return self._move(attempt, accept)

    def _table_round(self, attempt: int, accept) -> Outcome | None:
        """A round with the sub-assembly on the table where the base rests (no hand could hold
        it for every step): moved first to a spot where more steps work (once), and taken up by
        a hand for the steps the table cannot hold it for."""
        self.say(f"no hand can hold the sub-assembly: choosing with it on the table (round {attempt + 1})")
        self.tally.count(on_table=self.held_reason)
        t = time.perf_counter()
        choices = select_on_table(self.setting, rng=self.table_rng, exclude=self.exclude)
        if not choices[-1].solved and not self.moved_base:
            self.moved_base = True  # once: a later round keeps the spot
            found = relocated(
                self.setting,
                self.table_rng,
                self.config.regrasp,
                self.config.sequence.lift,
                self.exclude,
                beat=len(choices) - 1,
            )
            if found is not None:
                hop, choices = found
                self.hops.append(hop)
                self.setting = self.setting.with_layout({**self.setting.layout, hop.part: hop.T_to})
                self.tally.count(regrasps=(*self.tally.counts.regrasps, hop.part))
        self.tally.first["ik"] += time.perf_counter() - t
        if not choices[-1].solved:
            taken = take_up(
                self.setting,
                choices,
                rng=self.table_rng,
                arms=ARMS if self.setting.task.holding_arm is None else (self.setting.task.holding_arm,),
                exclude=self.exclude,
                deadline=self.deadline,
                spent=self.tally.choice,
                memory=self.memory,
            )
            if taken is None:
                reason = f"{self.held_reason}; on the table: {choices[-1].reason}"
                self.choices = choices
                return self.held_choices or choices, None, reason
            choices = taken
        self.choices = choices
        return self._move(attempt, accept)

    def _move(self, attempt: int, accept) -> Outcome | None:
        """The motions of the round's choices, judged; or why they failed and what that rules out."""
        config, choices = self.config, self.choices
        self.say(f"planning the motions (round {attempt + 1})")
        motion = build_segments(
            self.mover,
            self.start,
            choices,
            self.setting.grasps,
            config.select,
            gravity=config.gravity,
            hops=self.hops,
        )
        if motion.solved:
            return self._judged(attempt, motion, accept)
        self.reason = motion.reason
        if motion.step == 0:
            return choices, None, motion.reason  # a regrasp's motion: nothing the steps' choices can change
        log.info("round %d: step %d's motion failed: %s", attempt + 1, motion.step, motion.reason)
        self.exclude = _exclude_after(motion, choices, self.exclude)
        if time.perf_counter() > self.deadline:
            return choices, None, f"{motion.reason} (time limit of {config.time_limit:g} s reached)"
        return None

    def _regrasp(self, blocked: str) -> bool:
        """No grasp of ``blocked`` can be taken where it rests: turn it over first. Whether a
        regrasp was found."""
        self.tried.add(blocked)
        self.say(f"regrasping {blocked} through its stable placements")
        t = time.perf_counter()
        config = self.config
        found = plan_regrasps(
            self.setting, self.regrasp_rng, config.sequence.lift, config.regrasp, parts=[blocked]
        )
        self.tally.first["regrasp"] += time.perf_counter() - t
        self.setting = self.setting.with_layout(found.layout)
        self.hops += found.hops
        self.tally.count(regrasps=(*self.tally.counts.regrasps, *(h.part for h in found.hops)))
        self.stuck += found.stuck
        return bool(found.hops)

    def _judged(self, attempt: int, motion: Motion, accept) -> Outcome | None:
        """The plan, unless the judge rejects a step's choice: then that choice is ruled out."""
        rejected = accept(self.choices, motion)
        if rejected is None:
            return self.choices, motion, ""
        step, self.reason = rejected
        log.info("round %d: step %d rejected: %s", attempt + 1, step, self.reason)
        c = self.choices[step - 1]
        assert c.chosen is not None
        if c.on_table:
            self.exclude = self.exclude.adding(add=[(TABLE, c.step, c.chosen.add_grasp)])
            return None
        picked = (c.holding_arm, c.step, c.chosen.pose, c.chosen.hold_grasp, c.chosen.add_grasp)
        self.exclude = self.exclude.adding(pairs=[picked])
        return None


def _unsolved(last: StepChoice | None, stuck: list[str]) -> str:
    reason = last.reason if last is not None else "no step"
    if stuck:
        reason += (
            f"; {', '.join(stuck)}: no grasp that works in the assembly can be taken at the start "
            "pose, and no regrasp through the stable placements reaches one"
        )
    return reason


def _exclude_after(failed: Motion, choices: list[StepChoice], exclude: Exclusions) -> Exclusions:
    """What a failed motion rules out: the holding grasp when the base could not be fetched,
    the assembling grasp when its part could not be, else the step's pose and grasp pair."""
    c = choices[failed.step - 1]
    assert c.chosen is not None
    arm, ch = c.holding_arm, c.chosen
    if c.on_table:  # the inserting arm's grasp of the step's part
        return exclude.adding(add=[(TABLE, c.step, ch.add_grasp)])
    takes = {  # where a hand takes the base: its first held step, after the table or a put-down
        d.step
        for k, d in enumerate(choices)
        if not d.on_table and (k == 0 or choices[k - 1].on_table or choices[k - 1].put_down)
    }
    if failed.step in takes and failed.arm == arm:
        return exclude.adding(hold=[(arm, ch.hold_grasp)])
    lifted = failed.kind == "transfer" and "start state invalid" in failed.reason  # where the lift left it
    if (failed.kind in ("transit", "approach", "lift") or lifted) and failed.arm != arm:
        return exclude.adding(add=[(arm, c.step, ch.add_grasp)])
    return exclude.adding(pairs=[(arm, c.step, ch.pose, ch.hold_grasp, ch.add_grasp)])
