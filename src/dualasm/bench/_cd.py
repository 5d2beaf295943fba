"""``dualasm bench cd``: configurations/s of the fast validity check against coal's exact
check on the same scene (a built-in task: table, parts at their start poses, a part carried
in each hand), with the false-negative count and the false-positive rate."""

from __future__ import annotations

import statistics
import time
from typing import NamedTuple

import numpy as np

from ..collision import Attachment, ExactChecker, FastChecker, Obstacle, SphereModel
from ..geometry import make_pose, rpy_to_matrix
from ..robot import Robot
from ..task import load_task


def scene(robot: Robot, task_name: str, rng: np.random.Generator):
    task = load_task(task_name)
    h = robot.config.table.height
    obstacles = [Obstacle.table(robot.config.table)] + [
        Obstacle.part(p.part, task.T_world_start(p.name, h)) for p in task.parts[1:]
    ]

    def grip(part):
        R = rpy_to_matrix(rng.uniform(-np.pi, np.pi, 3))
        return make_pose(R, [0.02, 0.0, 0.0] - R @ part.mesh.bounds.mean(axis=0))

    attached = [
        Attachment("left", task.base.part, grip(task.base.part)),
        Attachment("right", task.parts[1].part, grip(task.parts[1].part)),
    ]
    return obstacles, attached


def configurations(robot: Robot, n: int, rng: np.random.Generator) -> np.ndarray:
    """Half near home (arms close to each other, the body and the table), half uniform."""
    near = robot.home + rng.normal(0.0, 0.5, (n // 2, robot.dof))
    q = np.vstack([near, robot.sample(n - n // 2, rng)])
    q[:, 0] = rng.uniform(-0.3, 0.3, n)
    return np.clip(q, robot.lower, robot.upper)


class CdResult(NamedTuple):
    fast: float
    """[configurations/s] of the fast checker, the median over the runs."""
    exact: float
    """[configurations/s] of coal's exact check."""
    ratio: float
    false_negatives: int
    """Configurations the fast checker calls free and coal does not (must be 0)."""
    false_positive_rate: float
    """Of the exactly free configurations, the share the fast checker refuses."""
    free: float
    """Share of the configurations coal calls free."""
    spheres: int


def bench_cd(robot: Robot, task_name: str, n: int, n_exact: int, runs: int, seed: int) -> CdResult:
    rng = np.random.default_rng(seed)
    model = SphereModel.for_robot(robot)
    obstacles, attached = scene(robot, task_name, rng)
    fast = FastChecker(robot, model, obstacles, attached)
    exact = ExactChecker(robot, model, obstacles, attached)
    q = configurations(robot, n, rng)
    fast.collision_free(q[:2])  # compile outside the timing
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        f = fast.collision_free(q)
        times.append(time.perf_counter() - t)
    t = time.perf_counter()
    e = exact.collision_free(q[:n_exact])
    exact_time = time.perf_counter() - t
    f = fast.collision_free(q[:n_exact])
    fast_rate = n / statistics.median(times)
    exact_rate = n_exact / exact_time
    return CdResult(
        fast_rate,
        exact_rate,
        fast_rate / exact_rate,
        int(np.sum(f & ~e)),
        float(np.sum(~f & e) / max(1, e.sum())),
        float(e.mean()),
        len(fast.spheres.radius),
    )
