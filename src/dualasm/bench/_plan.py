"""``dualasm bench plan``: the whole planner on built-in tasks over a range of seeds: solved
plans, median wall time, time per process (the first step and the later ones, as in the
paper's tables), and optionally every bundle re-checked with the exact checker; the whole
``dualasm plan`` command timed from outside, warm and as the first plan after installing."""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ..collision import FastChecker, SphereModel, compile_kernels
from ..errors import DualasmError
from ..plan import check_plan
from ..planner import PlanConfig, plan_task
from ..robot import Robot
from ..task import Task
from ..threads import fit_to_load


class PlanRow(NamedTuple):
    """One plan of the benchmark."""

    seed: int
    status: str
    digest: str
    reason: str
    wall_s: float
    threads: int
    """The compiled kernels' threads (the cores other processes left free)."""
    first: dict[str, float]
    """Seconds per process in step 1 (and the regrasps before it) ..."""
    later: dict[str, float]
    """... and in the later steps."""
    poses_tried: int
    pairs_tried: int
    check: str | None = None
    """``ok`` or how many findings the exact re-check made (``None``: not checked)."""
    motion_s: float = 0.0
    """How long the robot takes to carry the plan out, the makespan [s] (0 for a failed plan)."""
    arm_motion_s: float = 0.0
    """The arms' motion time added up [s] (the makespan when one arm moves at a time)."""


class PlanBenchResult(NamedTuple):
    task: str
    rows: list[PlanRow]
    solved: int
    median_s: float
    p90_s: float
    first_median: dict[str, float]
    later_median: dict[str, float]
    motion_median_s: float = 0.0
    """The solved plans' median makespan [s]."""
    arm_motion_median_s: float = 0.0
    """... and their median arm motion added up [s]."""


def bench_plan(
    task: Task,
    seeds: list[int],
    config: PlanConfig | None = None,
    check: bool = False,
    progress: Callable[[int, PlanRow], None] | None = None,
) -> PlanBenchResult:
    """Plan ``task`` once per seed (after one untimed warm-up plan, so compiled kernels are
    loaded); returns per-seed rows and medians."""
    robot = Robot.load(task.robot)
    compile_kernels(FastChecker(robot, SphereModel.for_robot(robot)))  # both forms, as after a first run
    plan_task(task, robot, seed=seeds[0], config=config)  # warm-up: kernels, caches
    rows = []
    for seed in seeds:
        threads = fit_to_load()  # as `dualasm plan` does: the cores other processes leave free
        t = time.perf_counter()
        plan = plan_task(task, robot, seed=seed, config=config)
        wall = time.perf_counter() - t
        verdict = None
        if check and plan.status == "solved":
            report = check_plan(plan)
            verdict = "ok" if report.ok else f"{len(report.findings)} findings"
        row = PlanRow(
            seed,
            plan.status,
            plan.digest(),
            plan.reason,
            wall,
            threads,
            dict(plan.stats.first_step),
            dict(plan.stats.later_steps),
            plan.stats.counts.poses_tried,
            plan.stats.counts.pairs_tried,
            verdict,
            plan.duration if plan.status == "solved" else 0.0,
            plan.motion_s if plan.status == "solved" else 0.0,
        )
        rows.append(row)
        if progress is not None:
            progress(seed, row)
    walls = np.array([r.wall_s for r in rows])
    keys = rows[0].first.keys()
    return PlanBenchResult(
        task.name,
        rows,
        sum(r.status == "solved" for r in rows),
        float(np.median(walls)),
        float(np.percentile(walls, 90)),
        {k: float(np.median([r.first[k] for r in rows])) for k in keys},
        {k: float(np.median([r.later[k] for r in rows])) for k in keys},
        float(np.median([r.motion_s for r in rows if r.status == "solved"] or [0.0])),
        float(np.median([r.arm_motion_s for r in rows if r.status == "solved"] or [0.0])),
    )


class CommandRun(NamedTuple):
    """One ``dualasm plan`` command, timed from outside its process."""

    command_s: float
    """The whole command [s]: the interpreter's start, imports, loading, planning, the bundle."""
    plan_s: float
    """The planning inside it [s] (the bundle's own wall time)."""
    status: str


#: How many times, 0.1 s apart, a timed command's left-over processes are waited for.
GROUP_POLLS = 1200


def _wait_for_group(pgid: int) -> None:
    """Wait until no process of group ``pgid`` (a command run in a session of its own, and what
    it left running: the first run's background compilation) is left, at most
    :data:`GROUP_POLLS` polls; then end what still runs."""
    for _ in range(GROUP_POLLS):
        try:
            os.killpg(pgid, 0)
        except ProcessLookupError:
            return
        time.sleep(0.1)
    with contextlib.suppress(ProcessLookupError):
        os.killpg(pgid, signal.SIGTERM)


def time_commands(task: str, seed: int, runs: int, *, cold: bool) -> list[CommandRun]:
    """Run ``dualasm plan TASK --seed SEED`` ``runs`` times, each in a process of its own, with the
    default flags. ``cold``: each with empty caches (numba's compiled kernels and dualasm's), as
    the first plan after installing; otherwise with the user's, as every later one."""
    from ..plan import read_bundle

    out = []
    for _ in range(runs):
        with tempfile.TemporaryDirectory(prefix="dualasm-bench-") as tmp:
            env = dict(os.environ)
            if cold:
                env["NUMBA_CACHE_DIR"] = str(Path(tmp) / "numba")
                env["DUALASM_CACHE"] = str(Path(tmp) / "cache")
            bundle = Path(tmp) / "bundle"
            command = [sys.executable, "-m", "dualasm", "plan", task, "--seed", str(seed)]
            command += ["--out", str(bundle)]
            t = time.perf_counter()
            pipe = subprocess.PIPE
            with subprocess.Popen(
                command, env=env, stdout=pipe, stderr=pipe, text=True, start_new_session=True
            ) as done:
                stdout, stderr = done.communicate()
            wall = time.perf_counter() - t
            _wait_for_group(done.pid)  # a compilation it left running must not slow the next run
            if done.returncode not in (0, 1) or not (bundle / "plan.json").is_file():
                tail = (stderr or stdout).strip().splitlines()[-1:] or ["no output"]
                said = f"`{' '.join(command[1:])}` exited {done.returncode}: {tail[0]}"
                raise DualasmError(f"bench plan: {said}")
            plan = read_bundle(bundle)
            out.append(CommandRun(wall, plan.stats.wall_s, plan.status))
    return out
