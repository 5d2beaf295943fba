"""Gravity-constrained motion: the left arm carries a task's base with its first part placed on
it, between two configurations that keep the part seated, with RRT-Connect whose samples are
projected onto the constraint; every state of the path keeps the part's removal direction more
than its threshold from gravity.

    python examples/05_motion.py blocks
"""

import itertools
import sys

import numpy as np

from dualasm.collision import Attachment, FastChecker, SphereModel
from dualasm.geometry import invert
from dualasm.gravity import HeldGravity
from dualasm.motion import ArmCheck, RrtConfig, edge_states, rrt_connect
from dualasm.planner import SelectConfig, Setting, StepContext, grasp_candidates
from dualasm.robot import Robot
from dualasm.space import GASpace
from dualasm.task import load_task

task = load_task(sys.argv[1] if len(sys.argv) > 1 else "blocks")
robot = Robot.load(task.robot)
model = SphereModel.for_robot(robot)
rng = np.random.default_rng(0)
setting = Setting.at_start(task, robot, model, GASpace.build(task, robot.arm("left").gripper), SelectConfig())
holdable = np.flatnonzero(grasp_candidates(StepContext(setting, 1, "left"), set(), set(), None).hold)
T_tcp_asm = invert(setting.grasps[task.base.name].T_part_tcp[holdable[0]])
first = task.steps[0]
loads = [
    Attachment("left", task.base.part, T_tcp_asm),
    Attachment("left", task.part(first.part).part, T_tcp_asm @ first.T_asm_part),
]
gravity = HeldGravity(robot, "left", T_tcp_asm, first.removal[None], [first.threshold_deg])
check = ArmCheck(FastChecker(robot, model, [setting.table], loads), "left", robot.home, gravity)
ends = []
while len(ends) < 2:  # two states that keep the part seated, projected onto the constraint
    q = gravity.project(check.sample(rng), target=0.05)
    if q is not None and check(q[None])[0] == 0:
        ends.append(q)
result = rrt_connect(
    *ends,
    check=check,
    sample=check.sample,
    rng=rng,
    project=gravity.project,
    config=RrtConfig(max_iterations=5000, time_limit=60.0),
)
print(f"{task.name}, threshold {first.threshold_deg:.0f} deg: {result.status} {result.reason}")
if result.solved:
    states = np.vstack([edge_states(a, b, 0.02) for a, b in itertools.pairwise(result.path)])
    margin = gravity.margins(states).min()
    n = result.stats.iterations
    print(f"  {len(result.path)} waypoints, {len(states)} states on the edges, {n} iterations")
    print(f"  smallest margin to the threshold on any state: {margin:.4f} (> 0: the part stays seated)")
