"""``dualasm bench paper``: the experiments of the paper's section VI on ``rings`` (Set 1) and
``blocks`` (Set 2), as a sweep of plans (:mod:`._sweep`), each a cell of its own:

- Tables 2, 4 and 6: plans over seeds at every grasp density × number of assembly positions.
  The density is the approach directions about each closing axis, in multiples of 8 (the
  default), so each denser set holds the one before it: more grasps, not other grasps (all of
  them: the planner's cap of grasps per part, ``--max-grasps``, is off here; 13
  directions, say, lack the 45 deg approach that ``blocks`` needs to be held by its handle);
  1 to 5 times the default spans the paper's 1 to 3.3 times;
- Table 3: both selection orders, as they come and when the first nine plans are rejected at
  step 1 (the tenth trial is the first that holds);
- Table 5: every assembly pose of each orientation set given to step 1 alone (exhaustive: the
  share of poses from which a whole plan follows), and the planner's own search over each set.

The paper's settings where they are stated: 4 assembly positions, 252 orientations (the 42
directions of our level-1 icosphere × 6 spins), 90 deg (Set 1) and 175 deg (Set 2), selection
order 2. ``blocks`` takes 12 spins: at 6 (every 60 deg) its third block has no pose that works
for both hands. As in the paper, a hand holds the sub-assembly throughout: neither the table
nor a put-down is tried (a failed cell would otherwise spend seconds on them)."""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from functools import cache

import numpy as np

from ._sweep import Cell

TASKS = ("rings", "blocks")
ORIENTATIONS = "icosphere1"
POSITIONS = 4
SPINS = {"rings": 6, "blocks": 12}
APPROACHES = 8
"""The grasp density of the paper's 200 · 234 grasps: our default."""
ORIENTATION_SETS = ("tetrahedron", "cube", "octahedron", "icosahedron", "dodecahedron", "icosphere1")
_CELL = f"{__name__}:plan_cell"


@dataclass(frozen=True)
class PaperSizes:
    """How much of the paper's design a run covers."""

    runs: int
    """Seeds per setting (the paper: the mean of ten)."""
    approaches: tuple[int, ...]
    """Grasp densities (approach directions per closing axis) of Tables 4 and 6."""
    positions: tuple[int, ...]
    """Assembly positions of Table 4's rows."""
    trial: int
    """Table 3: the first plan that holds is this one (the ones before are rejected)."""
    sets: tuple[str, ...]
    """Table 5's orientation sets ..."""
    set_positions: int
    """... at this many assembly positions."""

    @classmethod
    def of(cls, runs: int, quick: bool) -> PaperSizes:
        if quick:
            return cls(1, (APPROACHES, 2 * APPROACHES), (3, POSITIONS), 3, ("tetrahedron", "octahedron"), 1)
        densities = tuple(k * APPROACHES for k in range(1, 6))
        return cls(runs, densities, (3, POSITIONS, 5), 10, ORIENTATION_SETS, POSITIONS)


@dataclass(frozen=True)
class Knobs:
    """The paper's knobs of one cell of a sweep."""

    order: int = 2
    """Selection order."""
    approaches: int = APPROACHES
    """Approach directions per grasp (the grasp density)."""
    positions: int = POSITIONS
    orientations: str = ORIENTATIONS
    spins: int = 6
    reject_first: int = 0
    """That many plans are rejected at step 1 before one may hold (their pose and grasp pair
    excluded, as a failed motion's are)."""
    first_pose: int = -1
    """>= 0: step 1 only at this assembly pose."""


def plan_cell(task: str, seed: int, **knobs) -> dict:
    """One plan of a built-in task with the paper's ``knobs`` (the fields of :class:`Knobs`,
    as a cell of a sweep stores them) in a sweep's worker; the first plan of each task in a
    worker is preceded by an untimed one (kernels loaded, caches warm)."""
    from ..planner import PlanConfig, plan_task

    k = Knobs(**knobs)
    order, approaches, positions, orientations, spins = (
        k.order,
        k.approaches,
        k.positions,
        k.orientations,
        k.spins,
    )
    reject_first, first_pose = k.reject_first, k.first_pose
    loaded, robot = _loaded(task)
    config = PlanConfig().for_task(loaded)
    config = replace(
        config,
        space=replace(config.space, positions=positions, orientations=orientations, spins=spins),
        # the paper's densities, every grasp they give (the cap per part would flatten the sweep)
        grasps=replace(config.grasps, approaches=approaches, max_grasps=0),
        select=replace(config.select, order=order, first_poses=(first_pose,) if first_pose >= 0 else ()),
        attempts=config.attempts + reject_first,  # a rejection spends a round
        table=False,  # the paper's planner: a hand holds the sub-assembly throughout
        put_down=False,
    )
    rejected: list[int] = []

    def judge(_plan) -> tuple[int, str] | None:
        if len(rejected) < reject_first:
            rejected.append(1)
            return 1, f"rejected for the experiment ({len(rejected)} of {reject_first})"
        return None

    t = time.perf_counter()
    plan = plan_task(loaded, robot, seed=seed, config=config, judge=judge if reject_first else None)
    wall = time.perf_counter() - t
    counts = plan.stats.counts
    first = plan.steps[0].counts if plan.steps and plan.solved else None
    return {
        "status": plan.status,
        "reason": plan.reason,
        "wall_s": wall,
        "first": dict(plan.stats.first_step),
        "later": dict(plan.stats.later_steps),
        "poses_tried": counts.poses_tried,
        "pairs_tried": counts.pairs_tried,
        "rounds": counts.attempts,
        "rejected": len(rejected),
        "grasps": dict(counts.grasps),
        "assembly_poses": counts.assembly_poses,
        "chosen_from": list(first.chosen_from) if first is not None else [0, 0],
    }


@cache
def _loaded(task: str):
    """A task and its robot, loaded once per worker, with one untimed plan made of it."""
    from ..planner import plan_task
    from ..robot import Robot
    from ..task import load_task

    loaded = load_task(task)
    robot = Robot.load(loaded.robot)
    plan_task(loaded, robot, seed=0)  # warm-up: compiled kernels loaded, caches filled
    return loaded, robot


def step_one_poses(task: str, orientations: str, spins: int, positions: int) -> tuple[int, np.ndarray]:
    """How many assembly poses a set makes, and the ones the gravity filter keeps for step 1
    (the others cannot start a plan: they are not planned)."""
    from ..planner import PlanConfig
    from ..space import AssemblySpace
    from ..task import load_task

    loaded = load_task(task)
    config = PlanConfig().for_task(loaded).space
    space = AssemblySpace.for_task(
        loaded, replace(config, positions=positions, orientations=orientations, spins=spins)
    )
    return len(space), space.for_step(loaded, 1)


def plan_of(task: str, seed: int, **knobs) -> Cell:
    """The cell planning ``task`` at ``seed``: the paper's settings, but what ``knobs`` change
    (every parameter spelled out, so the same plan is one cell whichever table asks for it)."""
    params = {
        "task": task,
        "seed": seed,
        "order": 2,
        "approaches": APPROACHES,
        "positions": POSITIONS,
        "orientations": ORIENTATIONS,
        "spins": SPINS[task],
        "reject_first": 0,
        "first_pose": -1,
    }
    unknown = set(knobs) - set(params)
    assert not unknown, f"plan_of: unknown knobs {unknown}"
    return Cell(_CELL, {**params, **knobs})


@dataclass(frozen=True)
class PaperCells:
    """The cells of every table, by what they measure."""

    sizes: PaperSizes
    grid: dict[tuple[str, int, int], list[Cell]]
    """(task, approaches, positions) -> its plans over seeds (Tables 2, 4, 6)."""
    orders: dict[tuple[str, int, bool], list[Cell]]
    """(task, selection order, unlucky) -> plans over seeds (Table 3)."""
    forced: dict[tuple[str, str], tuple[int, list[Cell]]]
    """(task, orientation set) -> (its poses, a plan per pose the gravity filter keeps)."""
    search: dict[tuple[str, str], list[Cell]]
    """(task, orientation set) -> the planner's own search over seeds (Table 5)."""

    @classmethod
    def build(cls, sizes: PaperSizes, tasks: tuple[str, ...] = TASKS) -> PaperCells:
        seeds = range(sizes.runs)
        grid = {
            (t, a, n): [plan_of(t, s, approaches=a, positions=n) for s in seeds]
            for t in tasks
            for a in sizes.approaches
            for n in sizes.positions
        }
        orders = {}
        for t in tasks:
            for order in (1, 2):
                orders[(t, order, False)] = [plan_of(t, s, order=order) for s in seeds]
                orders[(t, order, True)] = [
                    plan_of(t, s, order=order, reject_first=sizes.trial - 1) for s in seeds
                ]
        forced, search = {}, {}
        for t in tasks:
            for name in sizes.sets:
                n, poses = step_one_poses(t, name, SPINS[t], sizes.set_positions)
                knobs = {"orientations": name, "positions": sizes.set_positions}
                forced[(t, name)] = (n, [plan_of(t, 0, first_pose=int(p), **knobs) for p in poses])
                search[(t, name)] = [plan_of(t, s, **knobs) for s in seeds]
        return cls(sizes, grid, orders, forced, search)

    def all(self) -> list[Cell]:
        """Every cell, the cheap tables first (a sweep cut short still fills them)."""
        out = [c for cells in self.grid.values() for c in cells]
        out += [c for cells in self.orders.values() for c in cells]
        out += [c for cells in self.search.values() for c in cells]
        out += [c for _, cells in self.forced.values() for c in cells]
        return out
