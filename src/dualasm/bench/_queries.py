"""Motion queries from the built-in tasks: the holding arm carrying the base (and the parts
placed on it) between random configurations that keep those parts seated."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..collision import Attachment, FastChecker, Obstacle, SphereModel
from ..geometry import invert
from ..gravity import HeldGravity
from ..motion import ArmCheck
from ..planner import SelectConfig, clear_of_insertions
from ..robot import Robot
from ..space import GASpace
from ..task import load_task


@dataclass(frozen=True, eq=False)
class Queries:
    check: ArmCheck
    gravity: HeldGravity | None
    starts: np.ndarray
    goals: np.ndarray
    label: str


def held_queries(task_name: str, n: int, seed: int, *, gravity: bool = True, side: str = "left") -> Queries:
    """``n`` start/goal pairs of the ``side`` arm holding the task's base (by a grasp the planner
    could choose: free at the start, in the assembly and of every insertion), with the first
    step's part placed on it: constrained by that part's removal direction when ``gravity``."""
    rng = np.random.default_rng(seed)
    task = load_task(task_name)
    robot = Robot.load(task.robot)
    h = robot.config.table.height
    ga = GASpace.build(task, robot.arm(side).gripper)
    base = task.base
    first = task.steps[0]
    grasps = ga.grasps[base.name]
    usable = np.flatnonzero(
        ga.free_at_start(base.name, h)
        & ga.free_in_assembly(base.name, [base.name, first.part])
        & clear_of_insertions(
            task, robot.arm(side).gripper, grasps, SelectConfig().along
        )  # as the planner holds it
    )
    grasp = int(rng.choice(usable))
    T_tcp_asm = invert(ga.grasps[base.name].T_part_tcp[grasp])
    attached = [
        Attachment(side, base.part, T_tcp_asm),
        Attachment(side, task.part(first.part).part, T_tcp_asm @ task.T_asm_part(first.part)),
    ]
    obstacles = [Obstacle.table(robot.config.table)] + [
        Obstacle.part(p.part, task.T_world_start(p.name, h))
        for p in task.parts
        if p.name not in (base.name, first.part)
    ]
    checker = FastChecker(robot, SphereModel.for_robot(robot), obstacles, attached)
    held = (
        HeldGravity(robot, side, T_tcp_asm, first.removal[None], [first.threshold_deg]) if gravity else None
    )
    constraint = HeldGravity(robot, side, T_tcp_asm, first.removal[None], [first.threshold_deg])
    check = ArmCheck(checker, side, robot.home, held)
    states = _feasible_states(check, constraint, 2 * n, rng)
    label = f"{task_name} {first.threshold_deg:.0f} deg" + ("" if gravity else " (no gravity)")
    return Queries(check, held, states[:n], states[n:], label)


def _feasible_states(check: ArmCheck, gravity: HeldGravity, n: int, rng: np.random.Generator) -> np.ndarray:
    """Valid arm states that keep the placed part seated (projected onto the constraint)."""
    out = []
    while len(out) < n:
        q = gravity.project(check.sample(rng), target=0.05)
        if q is not None and check(q[None])[0] == 0:
            out.append(q)
    return np.array(out)
