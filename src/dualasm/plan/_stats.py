"""What finding a plan cost: seconds per process and counts of what was tried."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

#: The processes the planner times (the paper's CD, IK and RRT among them).
PROCESSES = ("grasps", "regrasp", "cd", "ik", "rrt", "smooth", "linear")


@dataclass(frozen=True)
class StepCounts:
    """What choosing one step tried."""

    hold_grasps: int = 0
    """Holding grasps clear of the table and the parts."""
    add_grasps: int = 0
    """Assembling grasps clear of the table and the parts."""
    poses_tried: int = 0
    """Poses some holding grasp reaches, where the assembling grasps and the pairs were tried."""
    pairs_tried: int = 0
    poses_screened: int = 0
    """Poses whose holding IK was solved (batched) to find those worth trying."""
    chosen_from: tuple[int, int] = (0, 0)
    """The valid pairs the selection order produced at the chosen pose: how many holding grasps
    and how many assembling grasps they use (order 1: one holding grasp; order 2: all)."""


@dataclass(frozen=True)
class PlanCounts:
    """What one plan tried, over all its rounds."""

    grasps: Mapping[str, int] = field(default_factory=dict)
    """Per part, its grasps (before flipping)."""
    assembly_poses: int = 0
    assembly_poses_per_step: tuple[int, ...] = ()
    """Per step, the poses the gravity filter allows."""
    poses_screened: int = 0
    poses_tried: int = 0
    pairs_tried: int = 0
    attempts: int = 0
    """Rounds of choice and motion."""
    regrasps: tuple[str, ...] = ()
    """The part of each regrasp, in order."""
    on_table: str = ""
    """Why the sub-assembly rests on the table (empty: a hand holds it): no hand could hold it."""
    put_down: str = ""
    """Why the sub-assembly is set down and taken up again (empty: it is not): no hand could
    hold it for every step."""


@dataclass(frozen=True)
class PlanStats:
    wall_s: float = 0.0
    """[s] from the start of planning to the plan."""
    first_step: Mapping[str, float] = field(default_factory=dict)
    """Seconds per process (:data:`PROCESSES`) in step 1 and the regrasps before it."""
    later_steps: Mapping[str, float] = field(default_factory=dict)
    """... and in the later steps."""
    counts: PlanCounts = field(default_factory=PlanCounts)

    @property
    def process_s(self) -> dict[str, float]:
        """Seconds per process over the whole plan."""
        keys = dict.fromkeys([*self.first_step, *self.later_steps])
        return {k: self.first_step.get(k, 0.0) + self.later_steps.get(k, 0.0) for k in keys}
