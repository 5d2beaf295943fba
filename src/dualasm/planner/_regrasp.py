"""Regrasp through stable placements: when no grasp that works in the assembly can be taken
at a part's start pose, a hand picks the part with a grasp the start allows, sets it down on
another face at the same spot (a hop along the regrasp graph), and so on until the part rests
where a grasp that works in the assembly can be taken."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import networkx as nx
import numpy as np

from ..collision import SphereModel
from ..geometry import rot_z
from ..geometry._se3 import Array
from ..placements import nearest_placement, regrasp_graph
from ..robot import ARMS, Robot, solve_ik
from ..space import GASpace
from ..task import Task
from ._select import SCREEN_IK, pick_configs

#: Turns about the vertical tried for a new placement [rad].
YAWS = (0.0, np.pi / 2, np.pi, 3 * np.pi / 2)
#: Grasps sampled to decide whether a part can be taken where it rests.
SAMPLE = 64
#: A set-down part keeps this clear of the others' bounding boxes [m].
CLEARANCE = 0.01


@dataclass(frozen=True, eq=False)
class Hop:
    """One pick and set-down of ``part`` by ``arm``."""

    part: str
    arm: str
    grasp: int
    """Index into the part's grasps followed by their flipped copies."""
    T_from: Array = field(repr=False)
    """World pose before [m]."""
    T_to: Array = field(repr=False)
    """World pose after, resting on the table [m]."""
    q_pre_pick: Array = field(repr=False)
    """Planned configuration at the stand-off before the pick."""
    q_above: Array = field(repr=False)
    """Planned configuration with the part held just above its new pose."""


def plan_regrasps(
    task: Task,
    robot: Robot,
    ga: GASpace,
    model: SphereModel,
    rng: np.random.Generator,
    lift: float,
    parts: list[str] | None = None,
) -> tuple[Task, list[Hop], list[str]]:
    """For every part (of ``parts``, default all) that no arm can take at its start pose with
    a grasp that works in the assembly, hops that bring it to a stable placement where one
    can. Returns the task with the start poses the hops leave, the hops, and the parts for
    which none was found."""
    h = robot.config.table.height
    names = [p.name for p in task.parts]
    hops: list[Hop] = []
    stuck: list[str] = []
    for k, name in enumerate(names):
        if parts is not None and name not in parts:
            continue
        present = names if k == 0 else names[: k + 1]
        in_asm = np.tile(ga.free_in_assembly(name, present), 2)
        T_start = task.T_world_start(name, h)
        if _takeable(task, robot, model, ga, name, T_start, in_asm, rng):
            continue
        found = _hops_for(task, robot, model, ga, name, in_asm, rng, lift)
        if found is None:
            stuck.append(name)
            continue
        hops += found
        T_table = found[-1].T_to.copy()
        T_table[2, 3] -= h
        moved = tuple(
            dataclasses.replace(p, T_table_start=T_table) if p.name == name else p for p in task.parts
        )
        task = dataclasses.replace(task, parts=moved)
        ga = dataclasses.replace(ga, task=task)
    return task, hops, stuck


def _takeable(task, robot, model, ga, name, T_world, in_asm, rng, arms=ARMS) -> bool:
    """Whether some arm can pick ``name`` resting at ``T_world`` with a grasp that works in the
    assembly."""
    h = robot.config.table.height
    ok = np.flatnonzero(np.tile(ga.free_on_table(name, T_world, h), 2) & in_asm)
    ok = rng.permutation(ok)[:SAMPLE]  # a sample decides: the selection looks at them all
    grasps = ga.grasps[name].with_flips()
    return any(
        len(pick_configs(task, robot, model, arm, name, ok, grasps, rng, T_world_part=T_world)[0])
        for arm in arms
    )


def _hops_for(task, robot, model, ga, name, in_asm, rng, lift) -> list[Hop] | None:
    """The hops to the first placement (most stable first, each of ``YAWS``) from which the part
    can be taken for the assembly, along a shortest path of the regrasp graph."""
    h = robot.config.table.height
    part = task.part(name).part
    placements = ga.placements[name]
    graph = regrasp_graph(placements)
    T_start = task.T_world_start(name, h)
    here = nearest_placement(placements, task.part(name).T_table_start)
    others = [_bounds(p.part, task.T_world_start(p.name, h)) for p in task.parts if p.name != name]
    for target in np.argsort(-placements.margin):
        if target == here or not nx.has_path(graph, here, int(target)):
            continue
        path = nx.shortest_path(graph, here, int(target))
        for yaw in YAWS:
            poses = [_resting(part, placements.T_table_part[b], T_start, yaw, h) for b in path[1:]]
            if any(_overlaps(_bounds(part, T), others) for T in poses):
                continue
            if not _takeable(task, robot, model, ga, name, poses[-1], in_asm, rng):
                continue
            hops, T_from = [], T_start
            for T_to in poses:
                hop = _hop(task, robot, model, ga, name, T_from, T_to, rng, lift)
                if hop is None:
                    break
                hops.append(hop)
                T_from = T_to
            else:
                return hops
    return None


def _hop(task, robot, model, ga, name, T_from, T_to, rng, lift) -> Hop | None:
    """A grasp some arm can take at ``T_from`` and set down at ``T_to`` with: clear of the table
    and the other parts at both, IK and a clear stand-off at both, IK just above ``T_to``."""
    h = robot.config.table.height
    both = np.flatnonzero(np.tile(ga.free_on_table(name, T_from, h) & ga.free_on_table(name, T_to, h), 2))
    grasps = ga.grasps[name].with_flips()
    side = "left" if T_from[1, 3] > 0 else "right"  # the arm on the part's side first
    for arm in (side, "right" if side == "left" else "left"):
        idx, _, q_pre = pick_configs(task, robot, model, arm, name, both, grasps, rng, T_world_part=T_from)
        at_to = pick_configs(task, robot, model, arm, name, idx, grasps, rng, T_world_part=T_to)[0]
        keep = np.isin(idx, at_to)
        idx, q_pre = idx[keep], q_pre[keep]
        if not len(idx):
            continue
        T_above = T_to @ grasps.T_part_tcp[idx]
        T_above[:, 2, 3] += lift
        above = solve_ik(robot, arm, T_above, rng=rng, config=SCREEN_IK)
        if above.success.any():
            i = int(np.flatnonzero(above.success)[0])
            return Hop(name, arm, int(idx[i]), T_from, T_to, q_pre[i], above.q[i])
    return None


def _resting(part, T_table_part: Array, T_start: Array, yaw: float, table_height: float) -> Array:
    """Placement ``T_table_part`` turned by ``yaw`` with the centre of mass above the start's."""
    T = T_table_part.copy()
    T[:3, :3] = rot_z(yaw) @ T[:3, :3]
    com_start = T_start[:3, :3] @ part.com + T_start[:3, 3]
    com = T[:3, :3] @ part.com
    T[:2, 3] = com_start[:2] - com[:2]
    T[2, 3] += table_height
    return T


def _bounds(part, T: Array) -> Array:
    v = part.mesh.vertices @ T[:3, :3].T + T[:3, 3]
    return np.array([v.min(axis=0), v.max(axis=0)])


def _overlaps(box: Array, others: list[Array]) -> bool:
    return any(np.all(box[0] < o[1] + CLEARANCE) and np.all(o[0] < box[1] + CLEARANCE) for o in others)
