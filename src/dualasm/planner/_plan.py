"""The planner end to end: G-A spaces, step choices with backtracking, motions, timing."""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..collision import SphereModel
from ..grasps import GraspConfig
from ..motion import RrtConfig, time_path
from ..robot import Robot
from ..space import GASpace, SpaceConfig
from ..task import Task
from ._regrasp import plan_regrasps
from ._select import Exclusions, IkCache, StepChoice, select_all
from ._sequence import LIFT, PlanFailure, Segment, build_segments


@dataclass(frozen=True)
class PlanConfig:
    max_joint_step: float = 0.02
    """Successive waypoints differ by at most this in every joint [rad]."""
    acceleration: float = 1.0
    """Joint acceleration limit for timing [rad/s^2]."""
    rrt: RrtConfig = field(default_factory=RrtConfig)
    space: SpaceConfig = field(default_factory=SpaceConfig)
    grasps: GraspConfig = field(default_factory=GraspConfig)
    order: int = 2
    """Selection order (1: a holding grasp at a time; 2: every feasible pair at once)."""
    gravity: bool = True
    """False plans without the gravity constraint (to show what it prevents)."""
    planner: str = "dualasm"
    """``"dualasm"`` (our RRT-Connect) or an OMPL planner (``RRTConnect``, ``RRT``, ...)."""
    time_limit: float = 60.0
    """Wall time for the whole search [s]; past it the plan fails with that reason."""
    attempts: int = 8
    """Rounds of choice and motion: a motion that fails excludes what it was planned for."""


@dataclass(frozen=True, eq=False)
class TimedSegment:
    segment: Segment
    t: np.ndarray = field(repr=False)
    q: np.ndarray = field(repr=False)


@dataclass(frozen=True, eq=False)
class Plan:
    task: Task
    robot: Robot
    seed: int
    status: str
    reason: str
    choices: list[StepChoice]
    segments: list[TimedSegment]
    config: PlanConfig
    stats: dict


def plan_task(
    task: Task,
    robot: Robot,
    *,
    seed: int = 0,
    config: PlanConfig | None = None,
    progress: Callable[[str], None] | None = None,
) -> Plan:
    """Plan ``task`` on ``robot``; a plan that fails still comes back, with ``status`` and
    ``reason``. ``progress(text)`` hears what the planner is doing."""
    config = config or PlanConfig()
    say = progress or (lambda _text: None)
    rng = np.random.default_rng(seed)
    t0 = time.perf_counter()
    deadline = t0 + config.time_limit
    first = {"grasps": 0.0, "regrasp": 0.0, "cd": 0.0, "ik": 0.0, "rrt": 0.0, "smooth": 0.0, "linear": 0.0}
    rest = dict(first)
    say("grasps and assembly poses (G-A space)")
    t = time.perf_counter()
    ga = GASpace.build(task, robot.arm("left").gripper, config.grasps, space_config=config.space)
    model = SphereModel.for_robot(robot)
    first["grasps"] = time.perf_counter() - t
    counts = {
        "grasps": {n: len(g) for n, g in ga.grasps.items()},
        "assembly_poses": len(ga.assembly),
        "assembly_poses_per_step": [
            len(ga.assembly.for_step(task, s.index)) if config.gravity else len(ga.assembly)
            for s in task.steps
        ],
        "poses_tried": 0,
        "pairs_tried": 0,
        "attempts": 0,
    }
    grasps = {n: g.with_flips() for n, g in ga.grasps.items()}
    planned, hops, stuck, tried = task, [], [], set()
    counts["regrasps"] = []
    exclude = Exclusions()
    ik = IkCache()  # the same targets come back in later rounds
    choices: list[StepChoice] = []
    seq, reason = None, "no attempt"

    def spent(c: StepChoice) -> None:  # every step choice made, kept or not
        per = first if c.step == 1 else rest
        per["cd"] += c.seconds.get("cd", 0.0)
        per["ik"] += c.seconds.get("ik", 0.0)
        counts["poses_tried"] += c.counts.get("poses_tried", 0)
        counts["pairs_tried"] += c.counts.get("pairs_tried", 0)

    for attempt in range(config.attempts):
        counts["attempts"] += 1
        say(f"choosing poses, grasps and IK (round {attempt + 1})")

        choices = select_all(
            planned,
            robot,
            ga,
            model,
            rng=rng,
            exclude=exclude,
            order=config.order,
            gravity=config.gravity,
            deadline=deadline,
            spent=spent,
            ik=ik,
        )
        blocked = choices[-1].blocked if choices else None
        if blocked is not None and blocked not in tried:
            tried.add(blocked)
            # no grasp of that part can be taken where it starts: turn it over first, then again
            say(f"regrasping {blocked} through its stable placements")
            t = time.perf_counter()
            planned, found, none = plan_regrasps(planned, robot, ga, model, rng, LIFT, parts=[blocked])
            ga = dataclasses.replace(ga, task=planned)
            first["regrasp"] += time.perf_counter() - t
            hops += found
            counts["regrasps"] += [h.part for h in found]
            stuck += none
            if found:
                continue
        if choices and choices[-1].retry and attempt + 1 < config.attempts and time.perf_counter() < deadline:
            reason = choices[-1].reason
            continue  # the pick-ups' IK restarts differ in the next round
        if not choices or choices[-1].status != "solved":
            reason = choices[-1].reason if choices else "no step"
            if stuck:
                reason += (
                    f"; {', '.join(stuck)}: no grasp that works in the assembly can be taken at the start "
                    "pose, and no regrasp through the stable placements reaches one"
                )
            break
        say(f"planning the motions (round {attempt + 1})")
        try:
            seq = build_segments(
                task,
                robot,
                model,
                choices,
                grasps,
                rng,
                config.rrt,
                gravity=config.gravity,
                planner=config.planner,
                deadline=deadline,
                hops=tuple(hops),
            )
            break
        except PlanFailure as exc:
            reason = str(exc)
            if exc.step == 0:
                break  # a regrasp's motion: nothing the choices of the steps can change
            exclude = _exclude_after(exc, choices, exclude)
            if time.perf_counter() > deadline:
                reason += f" (time limit of {config.time_limit:g} s reached)"
                break
    else:
        reason += f" (after {config.attempts} rounds)"

    def done(status: str, reason: str, timed: list[TimedSegment]) -> Plan:
        process = {k: first[k] + rest[k] for k in first}
        stats = {
            "wall_s": time.perf_counter() - t0,
            "process_s": process,
            "process_s_first_step": first,
            "process_s_later_steps": rest,
            "counts": counts,
        }
        return Plan(task, robot, seed, status, reason, choices, timed, config, stats)

    if seq is None:
        return done("failed", reason, [])
    for step, per in seq.seconds.items():
        for k, v in per.items():
            (first if step <= 1 else rest)[k] += v  # regrasps (step 0) come before step 1
    say("timing the path")
    timed, t_end = [], 0.0
    for s in seq.segments:
        ts, qs = time_path(s.q, robot.velocity, config.acceleration, config.max_joint_step)
        timed.append(TimedSegment(s, ts + t_end, qs))
        t_end = float(timed[-1].t[-1])
    return done("solved", "", timed)


def _exclude_after(exc: PlanFailure, choices: list[StepChoice], exclude: Exclusions) -> Exclusions:
    """What a failed motion rules out: the holding grasp when the base could not be fetched,
    the assembling grasp when its part could not be, else the step's pose and grasp pair."""
    c = choices[exc.step - 1]
    if exc.step == 1 and exc.arm == c.holding_arm:
        return exclude.adding(hold=[(c.holding_arm, c.hold_grasp)])
    if exc.kind in ("transit", "approach", "lift") and exc.arm != c.holding_arm:
        return exclude.adding(add=[(c.holding_arm, c.step, c.add_grasp)])
    return exclude.adding(pairs=[(c.holding_arm, c.step, c.pose, c.hold_grasp, c.add_grasp)])
