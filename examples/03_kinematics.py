"""Kinematics and collision of the robot: batched forward kinematics, batched IK for many
targets in one call (checked by forward kinematics), and the fast collision checker against
coal's exact check on the same configurations.

    python examples/03_kinematics.py
"""

import numpy as np

from dualasm.collision import ExactChecker, FastChecker, Obstacle, SphereModel
from dualasm.robot import Robot, solve_ik

robot = Robot.load("nextage")
rng = np.random.default_rng(0)
q = robot.sample(200, rng)
T = robot.tcp(q, "right")  # (200, 4, 4) TCP poses of random configurations: reachable targets
res = solve_ik(robot, "right", T, rng=rng)
reached = robot.tcp(res.q, "right")
err = np.linalg.norm(reached[:, :3, 3] - T[:, :3, 3], axis=1)
worst = err[res.success].max() * 1e3
print(f"IK: {res.success.mean():.0%} of {len(T)} targets solved, largest position error {worst:.2f} mm")

model = SphereModel.for_robot(robot)
table = [Obstacle.table(robot.config.table)]
fast, exact = FastChecker(robot, model, table), ExactChecker(robot, model, table)
f, e = fast.collision_free(q), exact.collision_free(q)
print(
    f"collision: {e.mean():.0%} of {len(q)} configurations free (coal); the fast checker calls "
    f"{int(np.sum(f & ~e))} colliding ones free and {int(np.sum(~f & e))} free ones colliding"
)
