"""The planner's settings, one frozen config per stage, nested in :class:`PlanConfig`. Every
field is a knob: the command line is generated from these fields (their docstrings are the
help text, with units), and each config checks its values when it is made."""

from __future__ import annotations

from collections.abc import Collection
from dataclasses import dataclass, field, replace
from typing import Literal

from ..config import check_fields, config_error
from ..geometry.tolerances import FINAL_POS_TOL, FINAL_ROT_TOL
from ..grasps import GraspConfig
from ..motion import PLANNERS, RrtConfig, SmoothConfig
from ..plan import MAX_JOINT_STEP
from ..robot import IkConfig
from ..space import SpaceConfig
from ..task import Task


@dataclass(frozen=True)
class SelectConfig:
    """Choosing how a step is done: poses, grasps, IK and grasp pairs."""

    order: Literal[1, 2] = 2
    """Selection order (1: a holding grasp at a time against every assembling grasp; 2: every
    feasible pair at a pose at once)."""
    screen_ik: IkConfig = field(default_factory=lambda: IkConfig(restarts=6, stall=8))
    """IK while screening candidates at assembly poses (few restarts, and an attempt that stalls
    gives way to the next: most targets are tried once)."""
    pick_ik: IkConfig = field(default_factory=lambda: IkConfig(restarts=6))
    """IK of the pick-ups (solved once per grasp and round; a grasp missed here is lost to every
    step of the round, so with more restarts)."""
    seat_ik: IkConfig = field(
        default_factory=lambda: IkConfig(
            restarts=4, max_iter=60, pos_tol=FINAL_POS_TOL, rot_tol=FINAL_ROT_TOL
        )
    )
    """IK of the insertion's end while screening: as precise as the straight insertion ends."""
    insert_margin: float = 0.003
    """Clearance kept at the insertion configuration while choosing it [m]."""
    standoff: float = 0.05
    """The stand-off before a grasp (and after a release): back along the approach [m] ..."""
    standoff_rise: float = 0.03
    """... and up [m]."""
    max_insert_flip: float = 0.5
    """Largest joint change between the pre-insertion and the insertion configuration [rad]
    (no flip on the way in)."""
    max_approach_flip: float = 0.7
    """Of the pairs compared, one whose hand's stand-off and grasp differ by more than this in a
    joint [rad] comes after the others: its straight approach of a few centimetres crosses a
    wrist singularity or a joint limit."""
    rank_poses: int = 16
    """Poses per later step on which the holding grasps are ranked."""
    along: tuple[float, ...] = (0.0, 0.25, 0.5, 0.75, 1.0)
    """Where along its insertion a part (and the hand carrying it) is checked: fractions of the
    insertion distance, from seated (0) to the pre-insertion offset (1)."""
    max_backtracks: int = 10
    """Holding grasps tried per arm before giving up (a later step without a choice sends the
    search back to step 1 with another one)."""
    backtrack_apart: float = 0.02
    """A holding grasp that a later step failed with rules out, for the next tries, the grasps of
    the base like it: the hand within this distance [m] ..."""
    backtrack_apart_deg: float = 30.0
    """... and turned by less than this [deg] (the same grasp a little aside fails the same
    way; 0: only that grasp)."""
    max_poses: int = 0
    """Assembly poses tried per step (0: all that pass the gravity filter)."""
    compare_poses: int = 24
    """After the first assembly pose with a valid pair of grasps, up to this many more poses that
    put gravity the same way through the parts (other positions, turns about the vertical) are
    tried, and the pair whose arms get through the step soonest is taken (each straight move at
    its slowest joint's speed; 0: the first pair found, as the paper)."""
    joint_room: float = 0.5
    """Of the pairs compared, one that leaves the holding arm with every joint at least this far
    inside its limits [rad] comes before one that does not, however soon: a wrist wound to its
    stop leaves the next carry no way to turn the sub-assembly as gravity allows."""
    first_poses: tuple[int, ...] = ()
    """The assembly poses step 1 may use, indices into the assembly space (empty: every pose the
    gravity filter keeps), when a hand holds it; later steps choose freely."""

    def __post_init__(self) -> None:
        check_fields(
            self,
            choices={"order": (1, 2)},
            positive=("standoff", "rank_poses", "max_backtracks", "max_insert_flip", "max_approach_flip"),
            non_negative=(
                "insert_margin",
                "standoff_rise",
                "max_poses",
                "compare_poses",
                "joint_room",
                "backtrack_apart",
                "backtrack_apart_deg",
            ),
        )
        if any(p < 0 for p in self.first_poses):
            raise config_error("first_poses", self.first_poses, "indices >= 0")
        if not self.along or any(not 0.0 <= a <= 1.0 for a in self.along):
            raise config_error("along", self.along, "fractions in [0, 1], at least one")


@dataclass(frozen=True)
class SequenceConfig:
    """Turning the step choices into motions."""

    planner: str = "dualasm"
    """Motion planner: dualasm (RRT-Connect with the gravity projection) or OMPL's RRTConnect,
    RRT, BiTRRT, KPIECE1, PRM."""
    rrt: RrtConfig = field(default_factory=RrtConfig)
    smooth: SmoothConfig = field(default_factory=SmoothConfig)
    lift: float = 0.05
    """How far the hand lifts a part off the table [m]."""
    line_step: float = 0.005
    """Waypoints of straight moves at most this far apart [m]."""
    max_joint_jump: float = 0.1
    """Largest joint change between waypoints of a straight move [rad]."""

    def __post_init__(self) -> None:
        check_fields(self, positive=("lift", "line_step", "max_joint_jump"))
        if self.planner != "dualasm" and self.planner not in PLANNERS:
            raise config_error("planner", self.planner, f"dualasm or one of {', '.join(PLANNERS)}")


@dataclass(frozen=True)
class RegraspConfig:
    """Setting a part down on another face (at its spot, else at another free spot of the
    table) when no grasp that works in the assembly can be taken where it starts."""

    yaws_deg: tuple[float, ...] = (0.0, 90.0, 180.0, 270.0)
    """Turns about the vertical tried for a new placement [deg]."""
    sample: int = 64
    """Grasps sampled to decide whether a part can be taken where it rests."""
    clearance: float = 0.01
    """A set-down part keeps this clear of the others' bounding boxes [m]."""
    spots: int = 16
    """Other table spots tried after the part's own, nearest first (0: its own spot only)."""
    spot_step: float = 0.04
    """Spacing of the grid of table spots [m]."""

    def __post_init__(self) -> None:
        check_fields(self, positive=("sample", "spot_step"), non_negative=("clearance", "spots"))
        if not self.yaws_deg:
            raise config_error("yaws_deg", self.yaws_deg, "at least one angle")


@dataclass(frozen=True)
class PlanConfig:
    """Everything the planner can be told."""

    space: SpaceConfig = field(default_factory=SpaceConfig, metadata={"prefix": ""})
    grasps: GraspConfig = field(default_factory=GraspConfig, metadata={"prefix": ""})
    select: SelectConfig = field(default_factory=SelectConfig, metadata={"prefix": ""})
    sequence: SequenceConfig = field(default_factory=SequenceConfig, metadata={"prefix": ""})
    regrasp: RegraspConfig = field(default_factory=RegraspConfig)
    gravity: bool = True
    """The gravity constraint on the held sub-assembly (without it: to show what it prevents)."""
    max_joint_step: float = MAX_JOINT_STEP
    """Successive waypoints differ by at most this in every joint [rad]."""
    acceleration: float = 1.0
    """Joint acceleration limit for timing [rad/s^2]."""
    table: bool = True
    """When no hand can hold the sub-assembly for every step, keep it on the table where the
    base rests and insert the parts onto it there (without it: a hand holds it, as the paper
    plans, or the plan fails)."""
    put_down: bool = True
    """When no hand can hold the sub-assembly for every step, the hand holds it for the first
    steps, sets it down where the base started (the parts on it seated by gravity) and a hand
    takes it up again with another grasp for the rest (without it: a hand holds it for every
    step, or the table does)."""
    both_arms: bool = True
    """Both arms at once: an arm fetches its next part while the other still moves, where the two
    stay apart (without it: one arm at a time, as the paper plans)."""
    timing: Literal["optimal", "rest"] = "optimal"
    """How paths are timed: ``optimal`` the fastest along each whole path within the velocity
    and acceleration limits (slowed where a loose part would feel its gravity tilt past its
    threshold), ``rest`` stopping at the end of every straight stretch (the paper's)."""
    time_limit: float = 600.0
    """Wall time for the whole search [s]: an outer guard only (the search is bounded by counts:
    rounds, backtracks, poses, iterations); past it the plan fails with that reason."""
    attempts: int = 8
    """Rounds of choice and motion: a motion that fails excludes what it was planned for."""

    def __post_init__(self) -> None:
        check_fields(
            self,
            positive=("max_joint_step", "acceleration", "time_limit", "attempts"),
            choices={"timing": ("optimal", "rest")},
        )

    def for_task(self, task: Task, chosen: Collection[str] = ()) -> PlanConfig:
        """These settings with the assembly-space settings ``task`` needs (its ``[space]``),
        except the fields named in ``chosen`` (settings the user gave)."""
        given = {k: v for k, v in task.space.items() if k not in chosen}
        return replace(self, space=replace(self.space, **given)) if given else self
