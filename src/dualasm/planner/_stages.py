"""The stages of a step's choice, each a small function over the :class:`StepContext`:
:func:`grasp_candidates` (grasps clear of the table and the parts) → :func:`pick_ups_for_step`
(IK where the parts rest, the holding grasps ranked) → :func:`screen_poses` and :func:`pose_ik`
(IK at the assembly poses)
→ :func:`valid_pairs` (grasp pairs whose arms clear each other, by the selection order)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal, NamedTuple

import numpy as np

from ..geometry import Array, invert
from ..geometry.tolerances import OPEN_MARGIN
from ._context import PickUps, Scenes, StepContext, pick_ups
from ._ikcache import IkCache
from ._rank import rank_holds

Status = Literal["solved", "failed"]


@dataclass(frozen=True, eq=False)
class Candidates:
    """Masks over the flipped-extended grasp sets of the grasps a step may use."""

    status: Status
    reason: str = ""
    blocked: str | None = None
    """The part no grasp could be taken of where it rests, when that is why it failed."""
    hold: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool), repr=False)
    add: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool), repr=False)


def grasp_candidates(
    ctx: StepContext, exclude_hold: set[int], exclude_add: set[int], hold_grasp: int | None
) -> Candidates:
    """The holding grasps (step 1: clear at the start, in the assembly and of every later
    insertion while the hand holds it, but ``exclude_hold``; later: ``hold_grasp`` only) and the
    assembling grasps (clear where the part rests and in the sub-assembly, but ``exclude_add``;
    later steps: clear of the holding hand along the insertion)."""
    s = ctx.setting
    hold = s.free_in_assembly(ctx.base, s.names[: s.held_steps + 1])  # the parts while it holds
    if ctx.first:
        hold &= s.free_at_start(ctx.base)
        before = hold.any()
        hold &= s.clear_of_insertions(ctx.holding_arm)
        if before and not hold.any():
            reason = f"every holding grasp of {ctx.base} free at the start is in the way of a later insertion"
            return Candidates("failed", reason)
        hold[sorted(exclude_hold)] = False
    else:
        assert hold_grasp is not None, "a later step keeps the holding grasp of step 1"
        only = np.zeros_like(hold)
        only[hold_grasp] = hold[hold_grasp]
        hold = only
    add = s.free_at_start(ctx.step.part) & s.free_in_assembly(ctx.step.part, [*ctx.placed, ctx.step.part])
    add[sorted(exclude_add)] = False
    if not ctx.first:  # the other hand must clear the holding hand where it sets its part
        assert hold_grasp is not None
        add &= s.clear_of_hold(ctx.adder, ctx.step.part, hold_grasp)
    if not hold.any() or not add.any():
        blocked = ctx.base if not hold.any() else ctx.step.part
        return Candidates("failed", "no grasp clear of the table and the parts", blocked, hold, add)
    return Candidates("solved", "", None, hold, add)


@dataclass(frozen=True, eq=False)
class StepPickUps:
    """The pick-ups of a step: the assembling arm's of the added part, and (step 1) the holding
    arm's of the base, ranked; ``tiers`` are the orders in which the holding grasps meet the
    assembly poses (the best holding grasps at every pose first)."""

    status: Status
    reason: str = ""
    blocked: str | None = None
    add: PickUps | None = None
    hold: PickUps | None = None
    tiers: tuple[np.ndarray, ...] = ()


def pick_ups_for_step(ctx: StepContext, cand: Candidates, rng: np.random.Generator) -> StepPickUps:
    """IK of the pick-ups, once per grasp (the start poses do not depend on the assembly pose);
    at step 1 the holding grasps ranked by the room they leave the other hand."""
    s = ctx.setting
    add = pick_ups(s, ctx.adder, ctx.step.part, np.flatnonzero(cand.add), rng)
    hold_idx = rng.permutation(np.flatnonzero(cand.hold))  # seeded: backtracking sees varied grasps
    none = np.zeros((len(hold_idx), s.robot.dof))
    hold = PickUps(hold_idx, none, none)
    tiers = None
    if ctx.first:
        hold = pick_ups(s, ctx.holding_arm, ctx.base, hold_idx, rng)
        if s.held_steps > s.first_held and len(hold.idx):
            ranked = rank_holds(s, ctx.holding_arm, hold.idx, rng)
            if ranked.blocked is not None:
                reason = (
                    f"no grasp of {ranked.blocked} that works in the assembly can be taken where it starts"
                )
                return StepPickUps("failed", reason, ranked.blocked)
            order = ranked.order[
                ranked.score[ranked.order] >= 0
            ]  # the others leave some later part no way in
            hold = PickUps(*(a[order] for a in hold))
            if not len(hold.idx):
                return StepPickUps("failed", ranked.in_the_way(ctx.base, len(ranked.order)))
            score = ranked.score[order]
            best = np.flatnonzero(score == score.max())
            if len(best) < len(hold.idx):  # the best holding grasps at every pose first
                tiers = (best, np.arange(len(hold.idx)))
    if not len(add.idx) or not len(hold.idx):
        blocked = ctx.base if not len(hold.idx) else ctx.step.part
        return StepPickUps("failed", "no grasp reachable at the start poses", blocked)
    return StepPickUps("solved", "", None, add, hold, tiers or (np.arange(len(hold.idx)),))


class PoseIk(NamedTuple):
    """IK at one assembly pose: the rows of the holding grasps (of the tier) and of the
    assembling grasps that reach it, and the configurations of every row."""

    hold_rows: np.ndarray
    add_rows: np.ndarray
    q_hold: Array
    """``(tier, dof)`` the holding arm at the pose."""
    q_pre: Array
    """``(add, dof)`` the assembling arm at the pre-insertion."""
    q_ins: Array
    """``(add, dof)`` the assembling arm at the insertion."""


def pose_ik(ctx: StepContext, p: int, hold_idx: np.ndarray, add_idx: np.ndarray, ik: IkCache) -> PoseIk:
    """What :func:`screen_poses` solved at assembly pose ``p`` for the holding grasps
    ``hold_idx`` and the assembling grasps ``add_idx``: the holding arm there with the
    sub-assembly (clear of the table, the other arm at home), the other arm at the insertion (to
    the insertion's precision) and at the pre-insertion (no flip between them). A grasp the
    screen did not get to counts as not reached."""
    key = (ctx.step.part, p)
    hold = ik.result(ctx.holding_arm, ("hold", ctx.base, p), hold_idx)
    ins = ik.result(ctx.adder, ("insert", *key), add_idx)
    pre = ik.result(ctx.adder, ("pre", *key), add_idx)
    h_ok = np.flatnonzero(hold.success)
    h_ok = h_ok[_holding_clear(ctx, hold_idx[h_ok], hold.q[h_ok])]  # the other arm still at home
    no_flip = np.abs(pre.q - ins.q).max(axis=1) < ctx.setting.config.max_insert_flip
    a_ok = np.flatnonzero(ins.success & pre.success & no_flip)
    return PoseIk(h_ok, a_ok, hold.q, pre.q, ins.q)


def screen_poses(
    ctx: StepContext,
    poses: np.ndarray,
    hold_idx: np.ndarray,
    add_idx: np.ndarray,
    ik: IkCache,
    rng: np.random.Generator,
) -> np.ndarray:
    """The IK of assembly ``poses``, batched over all of them, each stage only where the one
    before it succeeded: the holding grasps ``hold_idx`` (screening precision); where one
    reaches with its arm clear, the assembling grasps ``add_idx`` near the insertion's end
    (screening precision), then exactly there (the insertion's precision, seeded from it), then
    at the pre-insertion (seeded from the insertion). Returns the poses where a holding grasp
    reaches clear, in order: at the others no pair can work. Kept in ``ik`` for
    :func:`pose_ik`."""
    s, arm, adder = ctx.setting, ctx.holding_arm, ctx.adder
    G1, G2 = ctx.hold_grasps, ctx.add_grasps
    T_asm = s.ga.assembly.T_world_asm
    hold_keys = [("hold", ctx.base, int(p)) for p in poses]
    ik.solve_many(
        arm,
        hold_keys,
        G1,
        hold_idx,
        lambda k, g: T_asm[poses[k]] @ G1.T_part_tcp[g],
        rng,
        config=s.config.screen_ik,
    )
    held = [ik.result(arm, key, hold_idx) for key in hold_keys]
    ok, q = np.array([h.success for h in held]), np.array([h.q for h in held])  # (poses, grasps)
    at, row = np.nonzero(ok)  # the holding arm there and clear: every pose in one check
    reached = np.zeros(len(poses), dtype=bool)
    reached[at[_holding_clear(ctx, hold_idx[row], q[at, row])]] = True
    live = poses[reached]
    if not len(live):
        return live
    T_seat = T_asm[live] @ ctx.T_asm_add  # the added part seated, at each live pose
    T_pre = T_asm[live] @ ctx.T_asm_pre @ ctx.T_asm_add
    stages = (  # the key, the part's poses, the IK settings, the stage it is seeded from
        ("near", T_seat, s.config.screen_ik, None),
        ("insert", T_seat, s.config.seat_ik, "near"),
        ("pre", T_pre, s.config.screen_ik, "insert"),
    )
    for name, T_part, config, after in stages:
        keys = [(name, ctx.step.part, int(p)) for p in live]
        before = [(after, ctx.step.part, int(p)) for p in live] if after else []
        idx = [add_idx[ik.result(adder, b, add_idx).success] for b in before] if after else add_idx
        ik.solve_many(
            adder,
            keys,
            G2,
            idx,
            lambda k, g, T_part=T_part: T_part[k] @ G2.T_part_tcp[g],
            rng,
            config=config,
            seed=(lambda k, g, before=before: ik.q(adder, before[k], g)) if after else None,
        )
    return live


def _holding_clear(ctx: StepContext, grasps: np.ndarray, q: Array) -> np.ndarray:
    """``(m,) bool``: the holding arm at ``q (m, dof)`` by ``grasps (m,)``, carrying the
    sub-assembly, clear of the table and of itself (the other arm at home)."""
    if not len(grasps):
        return np.zeros(0, dtype=bool)
    width = ctx.hold_grasps.width[grasps]
    return ctx.scenes.alone.valid(q, ctx.T_tcp_held(grasps), {ctx.holding_arm: width})


class PairSet(NamedTuple):
    """Candidate pairs at a pose: row ``r`` pairs holding grasp ``g1[r]`` with assembling grasp
    ``g2[r]``; configurations of both arms at the pre-insertion, at the insertion and with the
    other arm at its stand-off and at its pick-up; the carried parts in each hand."""

    i: np.ndarray
    j: np.ndarray
    g1: np.ndarray
    g2: np.ndarray
    q: Array
    q_off: Array
    q_pick: Array
    q_ins: Array
    T_load: Array
    """``(pairs, placed + 1, 4, 4)``: the placed parts in the holding hand, then the added part."""


def pair_set(
    ctx: StepContext, p: int, pik: PoseIk, hold_idx: np.ndarray, add: PickUps, bad: set[tuple[int, int, int]]
) -> PairSet:
    """Every pair of a reaching holding grasp and a reaching assembling grasp at pose ``p`` that
    may be valid, but the ``bad`` (pose, hold grasp, add grasp) triples. A grasp whose arm alone
    fails a test of :func:`pairs_ok` (the other arm left out) is in no valid pair, so it is left
    out before the pairs are made: the pairs' cost grows with the grasps that pass."""
    hold_rows, add_rows = _halves_ok(ctx, pik, hold_idx, add)
    i, j = (a.ravel() for a in np.meshgrid(hold_rows, add_rows, indexing="ij"))
    if bad:
        keep = np.array(
            [(int(p), int(a), int(b)) not in bad for a, b in zip(hold_idx[i], add.idx[j], strict=True)],
            dtype=bool,
        )
        i, j = i[keep], j[keep]
    return _pair_rows(ctx, pik, hold_idx, add, i, j)


def _pair_rows(
    ctx: StepContext,
    pik: PoseIk,
    hold_idx: np.ndarray,
    add: PickUps,
    i: np.ndarray,
    j: np.ndarray,
    home: str | None = None,
) -> PairSet:
    """The pairs of holding rows ``i`` and assembling rows ``j`` of ``pik``; ``home``'s arm at
    its home joints throughout, where given."""
    robot = ctx.setting.robot
    g1, g2 = hold_idx[i], add.idx[j]
    cols = robot.arm_columns[ctx.adder]
    q = pik.q_hold[i].copy()
    q[:, cols] = pik.q_pre[j][:, cols]
    q_ins = q.copy()
    q_ins[:, cols] = pik.q_ins[j][:, cols]
    q_off = pik.q_hold[i].copy()
    q_off[:, cols] = add.q_pre[j][:, cols]
    q_pick = pik.q_hold[i].copy()
    q_pick[:, cols] = add.q_pick[j][:, cols]
    if home is not None:
        at = robot.arm_columns[home]
        for a in (q, q_ins, q_off, q_pick):
            a[:, at] = robot.home[at]
    T_load = np.concatenate([ctx.T_tcp_held(g1), invert(ctx.add_grasps.T_part_tcp[g2])[:, None]], axis=1)
    return PairSet(i, j, g1, g2, q, q_off, q_pick, q_ins, T_load)


#: Each arm's grasps are checked alone first where a pose has at least this many pairs (below
#: it, checking the pairs whole costs less than the ten extra checks).
HALVES_FROM = 2048


def _halves_ok(
    ctx: StepContext, pik: PoseIk, hold_idx: np.ndarray, add: PickUps
) -> tuple[np.ndarray, np.ndarray]:
    """The holding rows and the assembling rows of ``pik`` whose arm passes :func:`pairs_ok`'s
    tests of that arm without the other (at home, left out of the tests: see
    :meth:`FastChecker.without_arm`), each row checked once. Exact where the joints neither arm
    moves (the waist) are the same in every row, as the holding arm's IK leaves them; else
    every row is kept."""
    hold_rows, add_rows = pik.hold_rows, pik.add_rows
    robot = ctx.setting.robot
    shared = np.setdiff1d(np.arange(robot.dof), np.concatenate(list(robot.arm_columns.values())))
    few = len(hold_rows) * len(add_rows) < HALVES_FROM
    if few or (len(shared) and np.ptp(pik.q_hold[hold_rows][:, shared], axis=0).max() > 0):
        return hold_rows, add_rows
    holder, adder = ctx.holding_arm, ctx.adder
    one = np.full(len(hold_rows), add_rows[0])
    halves = _pair_rows(ctx, pik, hold_idx, add, hold_rows, one, home=adder)
    hold_ok = pairs_ok(ctx, halves, np.arange(len(hold_rows)), ctx.scenes_without[adder])
    one = np.full(len(add_rows), hold_rows[0])
    halves = _pair_rows(ctx, pik, hold_idx, add, one, add_rows, home=holder)
    add_ok = pairs_ok(ctx, halves, np.arange(len(add_rows)), ctx.scenes_without[holder])
    return hold_rows[hold_ok], add_rows[add_ok]


def pairs_ok(ctx: StepContext, pairs: PairSet, rows: np.ndarray, scenes: Scenes | None = None) -> np.ndarray:
    """The ``rows`` whose pair is valid at the pre-insertion (both arms carrying, the jaws at the
    grasps' widths), with the other arm at its stand-off, at its pick-up and at home (jaws open
    by the approach margin: they take that width at home, before the arm sets off), and at the
    insertion; in the step's ``scenes`` (or others of the same kinds)."""
    sc = scenes or ctx.scenes
    holder, adder = ctx.holding_arm, ctx.adder
    w_hold, w_add = ctx.hold_grasps.width[pairs.g1], ctx.add_grasps.width[pairs.g2]
    robot = ctx.setting.robot

    def at_home(r: np.ndarray) -> Array:
        q = pairs.q_off[r].copy()
        q[:, robot.arm_columns[adder]] = robot.home[robot.arm_columns[adder]]
        return q

    tests = (  # the scene, the configurations of rows, the hands' loads, the assembling jaws beyond the grasp
        (sc.both, lambda r: pairs.q[r], pairs.T_load, 0.0),
        (sc.fetching, lambda r: pairs.q_off[r], pairs.T_load[:, :-1], 2 * OPEN_MARGIN),
        (sc.picking, lambda r: pairs.q_pick[r], pairs.T_load[:, :-1], 2 * OPEN_MARGIN),
        (sc.fetching, at_home, pairs.T_load[:, :-1], 2 * OPEN_MARGIN),
        (sc.inserting, lambda r: pairs.q_ins[r], pairs.T_load[:, :-1], 0.0),
    )
    for scene, q, loads, wider in tests:
        if not len(rows):
            break
        ok = scene.valid(q(rows), loads[rows], {holder: w_hold[rows], adder: w_add[rows] + wider})
        rows = rows[ok]
    return rows


def all_pairs_at_once(ctx: StepContext, pairs: PairSet) -> tuple[np.ndarray, int]:
    """Selection order 2: every feasible pair at the pose in one vectorised check."""
    rows = np.arange(len(pairs.i))
    return pairs_ok(ctx, pairs, rows), len(rows)


def one_hold_at_a_time(ctx: StepContext, pairs: PairSet) -> tuple[np.ndarray, int]:
    """Selection order 1: the holding grasps one at a time, each against every assembling
    grasp, up to the first that has a partner."""
    tried = 0
    for h in np.unique(pairs.i):
        rows = np.flatnonzero(pairs.i == h)
        tried += len(rows)
        ok = pairs_ok(ctx, pairs, rows)
        if len(ok):
            return ok, tried
    return np.zeros(0, dtype=np.int64), tried


#: The selection orders: which pairs are checked, and how many at a time. Both find the same
#: first pair; they differ in the work done.
SELECTION_ORDERS: dict[int, Callable[[StepContext, PairSet], tuple[np.ndarray, int]]] = {
    1: one_hold_at_a_time,
    2: all_pairs_at_once,
}


def valid_pairs(ctx: StepContext, pairs: PairSet) -> tuple[np.ndarray, int]:
    """The valid rows by the configured selection order, and how many pairs were checked."""
    return SELECTION_ORDERS[ctx.setting.config.order](ctx, pairs)
