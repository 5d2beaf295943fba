"""What the choice of a step works in: the :class:`Setting` of a round of the search (task,
robot, G-A spaces, where the parts rest on the table) and the :class:`StepContext` of one step
(its arms, grasp sets, allowed assembly poses and collision scenes), each built once."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import NamedTuple

import numpy as np

from ..collision import Attachment, FastChecker, Obstacle, SphereModel, gripper_links
from ..geometry import Array, invert
from ..geometry.tolerances import OPEN_MARGIN
from ..grasps import GraspSet
from ..robot import ARMS, Robot, solve_ik
from ..space import GASpace
from ..task import Step, Task
from ._config import SelectConfig
from ._insertion import clear_of_hold, clear_of_insertions


def other_arm(side: str) -> str:
    return "right" if side == "left" else "left"


@dataclass(frozen=True, eq=False)
class Setting:
    """Fixed for a round of the search: the task, the robot, the G-A spaces and where every part
    rests on the table (the start poses, or where regrasps left them)."""

    task: Task
    robot: Robot
    model: SphereModel
    ga: GASpace
    config: SelectConfig
    layout: Mapping[str, Array] = field(repr=False)
    """World pose ``(4, 4)`` of every part on the table, by name."""
    gravity: bool = True
    """Filter the assembly poses by the gravity constraint."""
    first_held: int = 1
    """The step at which a hand takes the sub-assembly (from the table, which holds it for the
    steps before)."""
    last_held: int | None = None
    """The last step that hand holds it for (``None``: to the end); after it the hand sets the
    sub-assembly down on the table (:mod:`dualasm.planner._put_down`)."""

    @classmethod
    def at_start(
        cls,
        task: Task,
        robot: Robot,
        model: SphereModel,
        ga: GASpace,
        config: SelectConfig,
        gravity: bool = True,
    ) -> Setting:
        h = robot.config.table.height
        layout = {p.name: task.T_world_start(p.name, h) for p in task.parts}
        return cls(task, robot, model, ga, config, layout, gravity)

    @property
    def table_height(self) -> float:
        return self.robot.config.table.height

    @property
    def names(self) -> list[str]:
        return [p.name for p in self.task.parts]

    @cached_property
    def grasps(self) -> dict[str, GraspSet]:
        """Every part's grasps followed by their flipped copies (``GraspSet.with_flips``): grasp
        indices in choices count in these sets."""
        return {n: g.with_flips() for n, g in self.ga.grasps.items()}

    @cached_property
    def table(self) -> Obstacle:
        return Obstacle.table(self.robot.config.table)

    def resting(self, but: tuple[str, ...] = ()) -> list[Obstacle]:
        """The parts on the table (but ``but``) where they rest."""
        return [Obstacle.part(p.part, self.layout[p.name]) for p in self.task.parts if p.name not in but]

    @cached_property
    def _known(self) -> dict[tuple, np.ndarray]:
        """Grasp masks already computed: every step choice of a round asks for the same ones."""
        return {}

    def _mask(self, key: tuple, make) -> np.ndarray:
        if key not in self._known:
            self._known[key] = make()
        return self._known[key].copy()  # callers narrow their copy in place

    def free_at_start(self, name: str) -> np.ndarray:
        """``(g,) bool`` of the flipped-extended grasps: clear of the table and the other parts
        where ``name`` rests."""
        return self._mask(
            ("start", name), lambda: np.tile(self.ga.free_at_start(name, self.table_height, self.layout), 2)
        )

    def free_in_assembly(self, name: str, present: list[str]) -> np.ndarray:
        """``(g,) bool`` of the flipped-extended grasps: clear of the parts ``present`` at their
        assembled poses, all along the insertion of a part that is inserted (``config.along``)."""
        return self._mask(
            ("assembly", name, *present),
            lambda: np.tile(self.ga.free_in_assembly(name, present, self.config.along), 2),
        )

    def clear_of_insertions(self, arm: str) -> np.ndarray:
        """``(g,) bool``: holding grasps of the base whose ``arm``'s hand clears every later part
        all along its insertion (see :func:`clear_of_insertions`)."""
        gripper = self.robot.arm(arm).gripper
        base = self.task.base.name
        steps = self.task.steps[self.first_held - 1 : self.last_held]
        return self._mask(
            ("insertions", arm, self.first_held, self.last_held),
            lambda: clear_of_insertions(self.task, gripper, self.grasps[base], self.config.along, steps),
        )

    def clear_of_hold(self, side: str, part: str, hold_grasp: int) -> np.ndarray:
        """``(g,) bool``: the grasps of ``part`` free at the start and in the assembly whose hand
        clears the holding hand (by grasp ``hold_grasp`` of the base) all along the part's
        insertion, both hands ``side``'s gripper (see :func:`clear_of_hold`). Kept: the search
        asks again for each holding grasp it ranks and at each later step."""
        names, G1 = self.names, self.grasps[self.task.base.name]

        def make() -> np.ndarray:
            free = self.free_at_start(part) & self.free_in_assembly(part, names[: names.index(part) + 1])
            gripper, T, w = self.robot.arm(side).gripper, G1.T_part_tcp[hold_grasp], G1.width[hold_grasp]
            return clear_of_hold(
                gripper, self.task, part, self.grasps[part], free, T, float(w), self.config.along
            )

        return self._mask(("hold-clear", side, part, int(hold_grasp)), make)

    def allowed_poses(self, k: int, limit: bool = True) -> np.ndarray:
        """Indices of the assembly poses step ``k`` may use (the gravity filter, when on, and
        ``config.first_poses`` at step 1), at most ``config.max_poses`` of them when ``limit``."""
        if self.gravity:
            poses = self.ga.assembly.for_step(self.task, k)
        else:
            poses = np.arange(len(self.ga.assembly))
        if k == 1 and self.config.first_poses:
            poses = poses[np.isin(poses, self.config.first_poses)]
        return poses[: self.config.max_poses] if limit and self.config.max_poses else poses

    @cached_property
    def robot_checker(self) -> FastChecker:
        """The robot alone: give it a scene with :meth:`FastChecker.with_scene`."""
        return FastChecker(self.robot, self.model)

    @cached_property
    def checker_but_gripper(self) -> dict[str, FastChecker]:
        """Per arm, the robot alone with that arm's gripper left out (checked as boxes)."""
        return {
            arm: FastChecker(self.robot, self.model, skip_links=sorted(gripper_links(self.robot, arm)))
            for arm in ARMS
        }

    def with_layout(self, layout: Mapping[str, Array]) -> Setting:
        return replace(self, layout=dict(layout))

    def taken_up_at(self, step: int, layout: Mapping[str, Array]) -> Setting:
        """This setting with the parts where ``layout`` says and a hand taking the sub-assembly
        from the table at ``step``."""
        return replace(self, layout=dict(layout), first_held=step)

    def held_until(self, step: int) -> Setting:
        """This setting with the hand holding the sub-assembly up to ``step`` only."""
        return replace(self, last_held=step)

    @property
    def held_steps(self) -> int:
        """The number of the last step a hand holds the sub-assembly for."""
        return len(self.task.steps) if self.last_held is None else self.last_held


class PickUps(NamedTuple):
    """The grasps an arm can pick a part with, and its configurations there."""

    idx: np.ndarray
    """``(m,) int`` grasp indices."""
    q_pick: Array
    """``(m, dof)`` at the grasp."""
    q_pre: Array
    """``(m, dof)`` at the stand-off before it."""


def pre_grasp(T_grasp: Array, config: SelectConfig) -> Array:
    """``(..., 4, 4)``: the stand-off before a grasp: back along the approach and up."""
    T = np.array(T_grasp, dtype=float)
    T[..., :3, 3] += -T[..., :3, 0] * config.standoff + np.array([0.0, 0.0, config.standoff_rise])
    return T


def pick_ups(
    setting: Setting,
    arm: str,
    name: str,
    idx: np.ndarray,
    rng: np.random.Generator,
    T_world_part: Array | None = None,
) -> PickUps:
    """The grasps ``idx`` of part ``name`` the arm can pick where it rests (or at
    ``T_world_part``, on the table), with the configurations at the grasp and at the stand-off:
    the stand-off clear of the table and the other parts (the jaws open by the approach
    margin), and at the grasp the arm (but the gripper, checked as boxes in the G-A space) too."""
    config, robot = setting.config, setting.robot
    grasps = setting.grasps[name]
    T_part = setting.layout[name] if T_world_part is None else T_world_part
    T_grasp = T_part @ grasps.T_part_tcp[idx]
    pick = solve_ik(robot, arm, T_grasp, rng=rng, config=config.pick_ik)
    idx, q_pick, T_grasp = idx[pick.success], pick.q[pick.success], T_grasp[pick.success]
    pre = solve_ik(robot, arm, pre_grasp(T_grasp, config), rng=rng, seed=q_pick, config=config.screen_ik)
    scene = [setting.table, *setting.resting(but=(name,))]
    ok = pre.success.copy()
    if ok.any():
        free = setting.robot_checker.with_scene(obstacles=scene)
        ok[ok] = free.valid(pre.q[ok], None, {arm: grasps.width[idx[ok]] + 2 * OPEN_MARGIN})
    if ok.any():
        reach = setting.checker_but_gripper[arm].with_scene(
            obstacles=[*scene, Obstacle.part(setting.task.part(name).part, T_part)]
        )
        ok[ok] = reach.valid(q_pick[ok])
    return PickUps(idx[ok], q_pick[ok], pre.q[ok])


class Scenes(NamedTuple):
    """The collision scenes of a step, the carried parts' poses given per configuration."""

    alone: FastChecker
    """The holding arm with the sub-assembly, the other arm at home."""
    both: FastChecker
    """Both arms, each with its load."""
    fetching: FastChecker
    """The holding arm with its load among the parts on the table (the other at its stand-off)."""
    inserting: FastChecker
    """At the insertion, with a margin, the assembling gripper left out (checked as boxes)."""
    picking: FastChecker
    """The holding arm with its load among the parts on the table, the other arm at a pick-up
    with its gripper left out (checked as boxes against the table's parts by the pick-ups)."""


@dataclass(frozen=True, eq=False)
class StepContext:
    """Step ``k`` (1-based) with ``holding_arm`` holding the base: built once per step choice."""

    setting: Setting
    k: int
    holding_arm: str

    @property
    def step(self) -> Step:
        return self.setting.task.steps[self.k - 1]

    @property
    def adder(self) -> str:
        return other_arm(self.holding_arm)

    @property
    def first(self) -> bool:
        """The step at which the holding hand takes the base (step 1, or the first after the
        table held it)."""
        return self.k == self.setting.first_held

    @property
    def base(self) -> str:
        return self.setting.task.base.name

    @cached_property
    def placed(self) -> list[str]:
        """The parts on the sub-assembly before this step (the base first)."""
        names = self.setting.names
        return names[: names.index(self.step.part)]

    @property
    def hold_grasps(self) -> GraspSet:
        return self.setting.grasps[self.base]

    @property
    def add_grasps(self) -> GraspSet:
        return self.setting.grasps[self.step.part]

    @cached_property
    def T_asm_add(self) -> Array:
        return self.setting.task.T_asm_part(self.step.part)

    @cached_property
    def T_asm_pre(self) -> Array:
        """The pre-insertion offset, assembly frame: back along the removal direction."""
        T = np.eye(4)
        T[:3, 3] = self.step.removal * self.step.insert_distance
        return T

    def T_tcp_held(self, hold_grasps: np.ndarray) -> Array:
        """``(n, placed, 4, 4)``: the placed parts in the holding hand, per holding grasp."""
        task, G1 = self.setting.task, self.hold_grasps
        return np.stack(
            [invert(G1.T_part_tcp[hold_grasps]) @ task.T_asm_part(n) for n in self.placed], axis=1
        )

    @cached_property
    def scenes_without(self) -> dict[str, Scenes]:
        """Per arm, the step's scenes with every test of that arm left out
        (:meth:`FastChecker.without_arm`)."""
        return {side: Scenes(*(c.without_arm(side) for c in self.scenes)) for side in ARMS}

    @cached_property
    def scenes(self) -> Scenes:
        s = self.setting
        part = lambda n: s.task.part(n).part  # noqa: E731
        held = [Attachment(self.holding_arm, part(n), np.eye(4)) for n in self.placed]
        added = Attachment(self.adder, part(self.step.part), np.eye(4))
        table = [s.table]
        alone = FastChecker(s.robot, s.model, table, held)
        on_table = s.resting(but=tuple(self.placed))
        inserting = FastChecker(
            s.robot,
            s.model,
            table,
            held,
            margin=s.config.insert_margin,
            skip_links=sorted(gripper_links(s.robot, self.adder)),
        )
        picking = FastChecker(
            s.robot, s.model, table + on_table, held, skip_links=sorted(gripper_links(s.robot, self.adder))
        )
        return Scenes(
            alone=alone,
            both=alone.with_scene(attached=[*held, added]),
            fetching=alone.with_scene(obstacles=table + on_table),
            inserting=inserting,
            picking=picking,
        )
