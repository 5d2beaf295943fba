"""Opening a task as the planner needs it."""

from __future__ import annotations

import dataclasses
from pathlib import Path

from ..errors import DualasmError
from ..precedence import with_inferred_removals
from ..task import Task, load_task


def open_task(source: str | Path, *, threshold_deg: float | None = None) -> Task:
    """The task ``source`` (a built-in name or a task file), the removal directions its file
    leaves to the meshes worked out, and with every step's threshold ``threshold_deg`` [deg]
    when given."""
    task = load_task(source)
    if task.pending:
        task = with_inferred_removals(task)
    return task if threshold_deg is None else with_threshold(task, threshold_deg)


def with_threshold(task: Task, threshold_deg: float) -> Task:
    """``task`` with the gravity threshold of every step replaced by ``threshold_deg`` [deg]."""
    if not 0.0 <= threshold_deg <= 180.0:
        raise DualasmError(f"threshold {threshold_deg} deg: expected degrees in [0, 180]")
    steps = tuple(dataclasses.replace(s, threshold_deg=threshold_deg) for s in task.steps)
    return dataclasses.replace(task, steps=steps, threshold_deg=threshold_deg)
