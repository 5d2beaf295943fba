"""Regrasp through stable placements: when no grasp that works in the assembly can be taken
at a part's start pose, a hand picks the part with a grasp the start allows, sets it down on
another face (a hop along the regrasp graph), and so on until the part rests where a grasp that
works in the assembly can be taken. The hops stay at the part's spot; where none works there
(the other face's footprint meets a neighbour, or no arm reaches it), the first hop carries the
part to another free spot of the table, the nearest first, and the rest are made there."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import networkx as nx
import numpy as np

from ..geometry import Array, rot_z
from ..placements import nearest_placement, regrasp_graph
from ..robot import ARMS, solve_ik
from ._config import RegraspConfig
from ._context import Setting, other_arm, pick_ups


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


class Regrasps(NamedTuple):
    layout: dict[str, Array]
    """Where every part rests once the hops are done (world poses)."""
    hops: list[Hop]
    stuck: list[str]
    """The parts that need a regrasp and for which none was found."""


def plan_regrasps(
    setting: Setting,
    rng: np.random.Generator,
    lift: float,
    config: RegraspConfig,
    parts: list[str] | None = None,
) -> Regrasps:
    """For every part (of ``parts``, default all) that no arm can take where it rests with a
    grasp that works in the assembly, hops that bring it to a stable placement where one can.
    ``lift`` [m]: how far a hand lifts a part off the table."""
    names = setting.names
    hops: list[Hop] = []
    stuck: list[str] = []
    for name in names:
        if parts is not None and name not in parts:
            continue
        in_asm = setting.free_in_assembly(name, setting.task.assembled_with(name))
        if _takeable(setting, name, setting.layout[name], in_asm, rng, config):
            continue
        found = _hops_for(setting, name, in_asm, rng, lift, config)
        if found is None:
            stuck.append(name)
            continue
        hops += found
        setting = setting.with_layout({**setting.layout, name: found[-1].T_to})
    return Regrasps(dict(setting.layout), hops, stuck)


def _takeable(
    setting: Setting, name: str, T_world: Array, in_asm: np.ndarray, rng, config: RegraspConfig, arms=ARMS
) -> bool:
    """Whether some arm can pick ``name`` resting at ``T_world`` with a grasp that works in the
    assembly (a seeded sample of the grasps decides: the selection looks at them all)."""
    free = np.tile(setting.ga.free_on_table(name, T_world, setting.table_height, setting.layout), 2)
    ok = rng.permutation(np.flatnonzero(free & in_asm))[: config.sample]
    return any(len(pick_ups(setting, arm, name, ok, rng, T_world_part=T_world).idx) for arm in arms)


def _hops_for(
    setting: Setting, name: str, in_asm, rng, lift: float, config: RegraspConfig
) -> list[Hop] | None:
    """The hops to the first placement (most stable first, each of the yaws) from which the part
    can be taken for the assembly, along a shortest path of the regrasp graph: at the part's own
    spot, else at the nearest other free spot where that works (the part moved there, on the
    same face if it can be taken so)."""
    part = setting.task.part(name).part
    placements = setting.ga.placements[name]
    graph = regrasp_graph(placements)
    T_start = setting.layout[name]
    others = [_bounds(p.part, setting.layout[p.name]) for p in setting.task.parts if p.name != name]
    own = (T_start[:3, :3] @ part.com + T_start[:3, 3])[:2]
    for k, spot in enumerate(_spots(setting, own, config)):
        for path in _paths(graph, placements, nearest_placement(placements, T_start), moved=k > 0):
            for yaw in np.radians(config.yaws_deg):
                h = setting.table_height
                poses = [_resting(part, placements.T_table_part[b], spot, yaw, h) for b in path]
                if any(_overlaps(_bounds(part, T), others, config.clearance) for T in poses):
                    continue
                if not _takeable(setting, name, poses[-1], in_asm, rng, config):
                    continue
                hops = _hops_along(setting, name, poses, rng, lift)
                if hops is not None:
                    return hops
    return None


def _paths(graph: nx.Graph, placements, here: int, *, moved: bool) -> list[list[int]]:
    """The placements a part goes through from placement ``here`` to each other one it can
    reach in the regrasp ``graph`` (most stable first, ``here`` left out), by shortest paths; with
    ``moved`` (to another spot), first ``here`` itself."""
    paths = [[here]] if moved else []
    for target in np.argsort(-placements.margin):
        if target != here and nx.has_path(graph, here, int(target)):
            paths.append(nx.shortest_path(graph, here, int(target))[1:])
    return paths


def _hops_along(setting: Setting, name: str, poses: list[Array], rng, lift: float) -> list[Hop] | None:
    """A hop from where the part rests to each of ``poses`` in turn, or ``None``."""
    hops, T_from = [], setting.layout[name]
    for T_to in poses:
        hop = _hop(setting, name, T_from, T_to, rng, lift)
        if hop is None:
            return None
        hops.append(hop)
        T_from = T_to
    return hops


def _spots(setting: Setting, own: Array, config: RegraspConfig) -> list[Array]:
    """Where a part's centre of mass may come to rest ``(2,)`` [m]: its own spot ``own``, then
    the nearest :attr:`RegraspConfig.spots` cells of a grid over the table."""
    table = setting.robot.config.table
    lo, hi = table.center - table.size / 2, table.center + table.size / 2
    xs, ys = (np.arange(a + config.spot_step / 2, b, config.spot_step) for a, b in zip(lo, hi, strict=True))
    cells = np.stack(np.meshgrid(xs, ys, indexing="ij"), axis=-1).reshape(-1, 2)
    order = np.argsort(np.linalg.norm(cells - own, axis=1), kind="stable")
    return [own, *cells[order][: config.spots]]


def _hop(setting: Setting, name: str, T_from: Array, T_to: Array, rng, lift: float) -> Hop | None:
    """A grasp some arm can take at ``T_from`` and set down at ``T_to`` with: clear of the table
    and the other parts at both, IK and a clear stand-off at both, IK just above ``T_to``."""
    h, ga = setting.table_height, setting.ga
    free = ga.free_on_table(name, T_from, h, setting.layout) & ga.free_on_table(name, T_to, h, setting.layout)
    both = np.flatnonzero(np.tile(free, 2))
    grasps = setting.grasps[name]
    side = "left" if T_from[1, 3] > 0 else "right"  # the arm on the part's side first
    for arm in (side, other_arm(side)):
        idx, _, q_pre = pick_ups(setting, arm, name, both, rng, T_world_part=T_from)
        at_to = pick_ups(setting, arm, name, idx, rng, T_world_part=T_to).idx
        keep = np.isin(idx, at_to)
        idx, q_pre = idx[keep], q_pre[keep]
        if not len(idx):
            continue
        T_above = T_to @ grasps.T_part_tcp[idx]
        T_above[:, 2, 3] += lift
        above = solve_ik(setting.robot, arm, T_above, rng=rng, config=setting.config.screen_ik)
        if above.success.any():
            i = int(np.flatnonzero(above.success)[0])
            return Hop(name, arm, int(idx[i]), T_from, T_to, q_pre[i], above.q[i])
    return None


def _resting(part, T_table_part: Array, spot: Array, yaw: float, table_height: float) -> Array:
    """Placement ``T_table_part`` turned by ``yaw`` with the centre of mass above ``spot (2,)``."""
    T = T_table_part.copy()
    T[:3, :3] = rot_z(yaw) @ T[:3, :3]
    com = T[:3, :3] @ part.com
    T[:2, 3] = spot - com[:2]
    T[2, 3] += table_height
    return T


def _bounds(part, T: Array) -> Array:
    v = part.mesh.vertices @ T[:3, :3].T + T[:3, 3]
    return np.array([v.min(axis=0), v.max(axis=0)])


def _overlaps(box: Array, others: list[Array], clearance: float) -> bool:
    return any(np.all(box[0] < o[1] + clearance) and np.all(o[0] < box[1] + clearance) for o in others)
