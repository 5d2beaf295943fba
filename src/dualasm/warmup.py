"""Compile the collision kernel in a second process while this one builds grasps and solves IK.

On a fresh install every compiled kernel is compiled once, before the first plan can use it
(numba caches it on disk after). The collision kernel is the last a plan needs and the longest
to compile, so `start` hands it to a background process at the start of ``dualasm plan``: on a
2-core machine the first plan waits about 6 s less. The process then compiles the kernel's
parallel loop, which the first plan does without (it checks on Python threads) and later runs
use; it carries on after ``dualasm plan`` has exited. The process runs at a lower priority, so on
a busy machine it takes no time from the plan; later runs find both cached and start none.
Whichever process compiles a kernel, it and so the plan are the same."""

from __future__ import annotations

import logging
import os
import subprocess
import sys

log = logging.getLogger(__name__)

#: How much lower the background process's priority is (``nice``).
NICENESS = 10


def collision_kernel_cached() -> bool:
    """Has the collision kernel a compiled version in numba's disk cache (of this source)?"""
    from .collision import kernel_cached

    return kernel_cached()


def start(robot: str) -> subprocess.Popen | None:
    """Compile the collision kernel in the background for ``robot`` (a built-in name or robot
    config file) unless it is cached; returns the process, or ``None`` when none was needed."""
    if collision_kernel_cached():
        return None
    log.info("compiling the collision kernel in the background (first run after installing)")
    return subprocess.Popen(
        [sys.executable, "-m", "dualasm.warmup", str(robot)],
        stdin=subprocess.DEVNULL,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )


def compile_collision_kernel(robot_source: str) -> None:
    """Compile (and cache) both forms of the collision kernel for ``robot_source`` with the
    argument types every plan uses."""
    from .collision import FastChecker, SphereModel, compile_kernels
    from .robot import Robot

    robot = Robot.load(robot_source)
    compile_kernels(FastChecker(robot, SphereModel.for_robot(robot)))


if __name__ == "__main__":
    os.nice(NICENESS)
    compile_collision_kernel(sys.argv[1] if len(sys.argv) > 1 else "nextage")
