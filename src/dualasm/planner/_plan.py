"""The planner end to end: G-A spaces, step choices with backtracking, motions, timing."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ..collision import SphereModel
from ..motion import RrtConfig, time_path
from ..robot import Robot
from ..space import GASpace, SpaceConfig
from ..task import Task
from ._select import StepChoice, select_all
from ._sequence import PlanFailure, Segment, build_segments


@dataclass(frozen=True)
class PlanConfig:
    max_joint_step: float = 0.02
    """Successive waypoints differ by at most this in every joint [rad]."""
    acceleration: float = 1.0
    """Joint acceleration limit for timing [rad/s^2]."""
    rrt: RrtConfig = field(default_factory=RrtConfig)
    space: SpaceConfig = field(default_factory=SpaceConfig)
    attempts: int = 3
    """Holding grasps tried when motions fail."""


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


def plan_task(task: Task, robot: Robot, *, seed: int = 0, config: PlanConfig | None = None) -> Plan:
    """Plan ``task`` on ``robot``; a plan that fails still comes back, with ``status`` and ``reason``."""
    config = config or PlanConfig()
    rng = np.random.default_rng(seed)
    t0 = time.perf_counter()
    process = {"grasps": 0.0, "cd": 0.0, "ik": 0.0, "rrt": 0.0, "linear": 0.0, "timing": 0.0}
    t = time.perf_counter()
    ga = GASpace.build(task, robot.arm("left").gripper, space_config=config.space)
    model = SphereModel.for_robot(robot)
    process["grasps"] = time.perf_counter() - t
    counts = {
        "grasps": {n: len(g) for n, g in ga.grasps.items()},
        "assembly_poses": len(ga.assembly),
        "poses_tried": 0,
        "pairs_tried": 0,
        "attempts": 0,
    }
    grasps = {n: g.with_flips() for n, g in ga.grasps.items()}
    excluded: set[tuple[str, int]] = set()
    choices: list[StepChoice] = []
    seq, reason = None, "no attempt"
    for _ in range(config.attempts):  # a motion that fails sends the search to another holding grasp
        counts["attempts"] += 1
        choices = select_all(task, robot, ga, model, rng=rng, exclude=frozenset(excluded))
        for c in choices:
            process["cd"] += c.seconds.get("cd", 0.0)
            process["ik"] += c.seconds.get("ik", 0.0)
            counts["poses_tried"] += c.counts.get("poses_tried", 0)
            counts["pairs_tried"] += c.counts.get("pairs_tried", 0)
        if not choices or choices[-1].status != "solved":
            reason = choices[-1].reason if choices else "no step"
            break
        try:
            seq = build_segments(task, robot, model, choices, grasps, rng, config.rrt)
            break
        except PlanFailure as exc:
            reason = str(exc)
            excluded.add((choices[0].holding_arm, choices[0].hold_grasp))

    def done(status: str, reason: str, timed: list[TimedSegment]) -> Plan:
        stats = {"wall_s": time.perf_counter() - t0, "process_s": process, "counts": counts}
        return Plan(task, robot, seed, status, reason, choices, timed, config, stats)

    if seq is None:
        return done("failed", reason, [])
    process["rrt"], process["linear"] = seq.seconds["rrt"], seq.seconds["linear"]
    t = time.perf_counter()
    timed, t_end = [], 0.0
    for s in seq.segments:
        ts, qs = time_path(s.q, robot.velocity, config.acceleration, config.max_joint_step)
        timed.append(TimedSegment(s, ts + t_end, qs))
        t_end = float(timed[-1].t[-1])
    process["timing"] = time.perf_counter() - t
    return done("solved", "", timed)
