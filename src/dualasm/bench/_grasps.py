"""``dualasm bench grasps``: grasp synthesis time per part, hand-pose collision checks per
second (vectorised vs a per-pose coal loop, near contact), and the time to check a task's
whole G-A space (all grasps x all assembly poses)."""

from __future__ import annotations

import statistics
import time
from typing import NamedTuple

import numpy as np

from ..collision import ConvexSet, exact_hands_free, hands_free
from ..geometry import make_pose, rpy_to_matrix
from ..grasps import parallel_grasps
from ..robot import Robot
from ..space import GASpace
from ..task import load_task


def _median(fn, runs: int) -> float:
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


class GraspsResult(NamedTuple):
    synthesis_s: dict[str, float]
    """Per part, the median seconds to synthesise its grasps."""
    counts: dict[str, int]
    """Per part, its grasps."""
    rate: float
    """Hand poses checked per second near contact, vectorised."""
    exact_rate: float
    """... by a per-pose coal loop."""
    false_negatives: int
    false_positive_rate: float
    space_checks: int
    """Hand poses checked for the task's whole G-A space ..."""
    space_s: float
    """... in this many seconds."""
    poses: int
    """Assembly poses."""


def bench_grasps(task_name: str, runs: int, seed: int, n_exact: int) -> GraspsResult:
    task = load_task(task_name)
    robot = Robot.load(task.robot)
    gripper = robot.arm("left").gripper
    h = robot.config.table.height
    parallel_grasps(task.parts[1].part, gripper)  # compile outside the timing
    synthesis = {p.name: _median(lambda p=p: parallel_grasps(p.part, gripper), runs) for p in task.parts}
    counts = {p.name: len(parallel_grasps(p.part, gripper)) for p in task.parts}

    # near contact: the first added part's grasps, that part posed all around the base
    rng = np.random.default_rng(seed)
    added, base = task.parts[1].part, task.base.part
    g = parallel_grasps(added, gripper)
    n_poses = max(1, 200_000 // len(g))
    poses = make_pose(
        rpy_to_matrix(rng.uniform(-np.pi, np.pi, (n_poses, 3))),
        rng.uniform([-0.08, -0.08, -0.04], [0.08, 0.08, 0.12], (n_poses, 3)),
    )
    obstacles = ConvexSet(base.pieces)
    rate = (
        n_poses * len(g) / _median(lambda: hands_free(gripper, g.T_part_tcp, g.width, obstacles, poses), runs)
    )
    T = (poses[:, None] @ g.T_part_tcp[None]).reshape(-1, 4, 4)[:n_exact]
    w = np.tile(g.width, n_poses)[:n_exact]
    t = time.perf_counter()
    exact = exact_hands_free(gripper, T, w, base.pieces)
    exact_rate = n_exact / (time.perf_counter() - t)
    fast = hands_free(gripper, g.T_part_tcp, g.width, obstacles, poses).ravel()[:n_exact]

    ga = GASpace.build(task, gripper, use_cache=False)
    names = [p.name for p in task.parts]

    def whole_space() -> int:
        checked = 0
        for name in names:
            checked += len(ga.free_at_start(name, h))
        for i, step in enumerate(task.steps):
            present = names[: i + 2]
            for name in (names[0], step.part):
                checked += len(ga.free_in_assembly(name, present))
                checked += ga.free_of_table(name, ga.assembly.T_world_asm, h).size
        return checked

    checked = whole_space()
    space_s = _median(whole_space, runs)
    return GraspsResult(
        synthesis,
        counts,
        rate,
        exact_rate,
        int(np.sum(fast & ~exact)),
        float(np.sum(~fast & exact) / max(1, exact.sum())),
        checked,
        space_s,
        len(ga.assembly),
    )
