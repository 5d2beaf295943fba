"""Choosing how a step is done (the paper's "assembly pose and IK" stage): an assembly pose
that gravity allows, a grasp for each hand that is clear of the table and the parts at the
start and in the assembly, IK for pick-up, pre-insertion and insertion, and a pair of grasps
whose two arms are clear of each other. Selection order 2: every feasible grasp of both hands
at a pose first, then the pairs."""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import trimesh

from ..collision import Attachment, ConvexSet, FastChecker, Obstacle, SphereModel, gripper_boxes, hands_free
from ..collision._fast import gripper_links
from ..collision._hand import OPEN_MARGIN
from ..collision._world import moved
from ..geometry._se3 import Array, invert, make_pose
from ..motion._linear import FINAL_POS_TOL, FINAL_ROT_TOL
from ..robot import IkConfig, Robot, solve_ik
from ..space import GASpace
from ..task import Task

#: IK while screening candidates: a few restarts, since most candidates are tried only once.
SCREEN_IK = IkConfig(restarts=4)
#: IK of the pick-ups: solved once per grasp and round, and a grasp missed here is lost to every
#: step of the round, so with more restarts (a round that finds no pair tries again).
PICK_IK = IkConfig(restarts=6)
#: IK of the insertion's end while screening: as precise as the straight insertion ends.
SEAT_IK = IkConfig(restarts=4, max_iter=60, pos_tol=FINAL_POS_TOL, rot_tol=FINAL_ROT_TOL)
#: Clearance kept at the insertion configuration while choosing it [m].
INSERT_MARGIN = 0.003
#: The stand-off before a grasp: back along the approach and up [m].
APPROACH = 0.05
RISE = 0.03


@dataclass(frozen=True, eq=False)
class StepChoice:
    """How step ``step`` is done, or why it cannot be (``status`` ``"failed"``, ``reason``)."""

    status: str
    reason: str
    step: int
    holding_arm: str
    pose: int = -1
    """Index into the assembly space."""
    T_world_asm: Array = field(default_factory=lambda: np.eye(4), repr=False)
    hold_grasp: int = -1
    add_grasp: int = -1
    q_pick_hold: Array = field(default_factory=lambda: np.zeros(0), repr=False)
    """Planned configurations (robot.dof): the holding arm at its pick-up (step 1) ..."""
    q_assembly: Array = field(default_factory=lambda: np.zeros(0), repr=False)
    """... both arms at the assembly pose, the added part at its pre-insertion offset ..."""
    q_insert: Array = field(default_factory=lambda: np.zeros(0), repr=False)
    """... and after the insertion."""
    q_pick_add: Array = field(default_factory=lambda: np.zeros(0), repr=False)
    q_pre_hold: Array = field(default_factory=lambda: np.zeros(0), repr=False)
    """The stand-offs above the parts before grasping (see :func:`pre_grasp`)."""
    q_pre_add: Array = field(default_factory=lambda: np.zeros(0), repr=False)
    counts: dict = field(default_factory=dict)
    seconds: dict = field(default_factory=dict)
    blocked: str | None = None
    """The part no grasp could be taken of at its start pose, when that is why it failed."""
    retry: bool = False
    """Failed after trying every pose: another round (other IK restarts at the pick-ups) may
    find what this one missed."""


@dataclass(frozen=True)
class Exclusions:
    """What the search must not try again: holding grasps ``(arm, grasp)``, assembling grasps
    ``(arm, step, grasp)`` and pairs ``(arm, step, pose, hold grasp, add grasp)`` (``arm``: the
    holding arm)."""

    hold: frozenset = frozenset()
    add: frozenset = frozenset()
    pairs: frozenset = frozenset()

    def adding(self, hold=(), add=(), pairs=()) -> Exclusions:
        return Exclusions(self.hold | set(hold), self.add | set(add), self.pairs | set(pairs))


class _Solved:
    def __init__(self, success: np.ndarray, q: Array):
        self.success, self.q = success, q


class IkCache:
    """IK of grasps at assembly poses, kept across the search's backtracks and rounds (the
    targets do not change): per (arm, key) every grasp of the set solved so far."""

    def __init__(self):
        self._entries: dict[tuple, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}

    def solve(
        self,
        robot: Robot,
        arm: str,
        key: tuple,
        grasps,
        idx: np.ndarray,
        targets,
        rng,
        seed=None,
        config=None,
    ) -> _Solved:
        """Success and configurations for grasps ``idx`` of the set ``grasps``; ``targets(g)``
        gives the TCP poses of grasps ``g`` not solved yet, ``seed(g)`` (optional) their seeds;
        ``config`` (default ``SCREEN_IK``) must stay the same for a key."""
        n = len(grasps)
        done, ok, q = self._entries.setdefault(
            (arm, *key), (np.zeros(n, dtype=bool), np.zeros(n, dtype=bool), np.zeros((n, robot.dof)))
        )
        todo = np.unique(idx[~done[idx]])
        if len(todo):
            res = solve_ik(
                robot,
                arm,
                targets(todo),
                rng=rng,
                seed=None if seed is None else seed(todo),
                config=config or SCREEN_IK,
            )
            ok[todo], q[todo], done[todo] = res.success, res.q, True
        return _Solved(ok[idx], q[idx])

    def q(self, arm: str, key: tuple, idx: np.ndarray) -> Array:
        return self._entries[(arm, *key)][2][idx]


def _other(side: str) -> str:
    return "right" if side == "left" else "left"


def select_step(
    task: Task,
    robot: Robot,
    ga: GASpace,
    model: SphereModel,
    k: int,
    holding_arm: str,
    *,
    rng: np.random.Generator,
    hold_grasp: int | None = None,
    max_poses: int | None = None,
    exclude: Exclusions | None = None,
    order: int = 2,
    gravity: bool = True,
    deadline: float = math.inf,
    ik: IkCache | None = None,
) -> StepChoice:
    """Choose pose, grasps and configurations for step ``k`` (1-based) with ``holding_arm``
    holding the base; from step 2 on the holding grasp is given (``hold_grasp``). What
    ``exclude`` names is not tried (backtracking, motions that failed). Grasp indices count the
    grasp set followed by its flipped copy (``GraspSet.with_flips``).

    ``order`` 2 checks every feasible pair at a pose in one batch; order 1 takes the holding
    grasps one at a time and checks each against every feasible assembling grasp. Both find
    the same pair (the first holding grasp that has a partner, with its first partner); they
    differ in the work done. Without ``gravity`` the assembly poses are not filtered by it.
    Past ``deadline`` (``time.perf_counter()``) the search gives up with that reason."""
    exclude = exclude or Exclusions()
    ik = ik or IkCache()
    t0 = time.perf_counter()
    seconds = {"cd": 0.0, "ik": 0.0}
    step = task.steps[k - 1]
    names = [p.name for p in task.parts]
    placed = names[: names.index(step.part)]
    h = robot.config.table.height
    adder = _other(holding_arm)
    base = task.base.name

    poses = ga.assembly.for_step(task, k) if gravity else np.arange(len(ga.assembly))
    if max_poses is not None:
        poses = poses[:max_poses]
    if not len(poses):
        return _fail(
            "no assembly pose keeps the placed parts seated (their gravity thresholds exclude every "
            f"orientation of the {len(ga.assembly)} poses)",
            k,
            holding_arm,
            {"poses_tried": 0, "pairs_tried": 0},
            seconds,
            t0,
        )

    t = time.perf_counter()
    # the holding hand keeps its grasp to the end: it must clear every part of the product;
    # each grasp is also tried turned half a turn about its approach (the same hold for a
    # symmetric gripper, another wrist roll for the arm)
    hold_ok = np.tile(ga.free_in_assembly(base, names), 2)
    if k == 1:
        hold_ok &= np.tile(ga.free_at_start(base, h), 2)
        before = hold_ok.any()
        hold_ok &= clear_of_insertions(ga, task, robot.arm(holding_arm).gripper, ga.grasps[base].with_flips())
        if before and not hold_ok.any():
            reason = (
                f"every holding grasp of {base} free at the start is in the way of a later part's insertion"
            )
            return _fail(reason, k, holding_arm, {"poses_tried": 0, "pairs_tried": 0}, seconds, t0)
        hold_ok[[g for arm, g in exclude.hold if arm == holding_arm]] = False
    else:
        only = np.zeros_like(hold_ok)
        only[hold_grasp] = hold_ok[hold_grasp]
        hold_ok = only
    add_ok = np.tile(ga.free_at_start(step.part, h) & ga.free_in_assembly(step.part, [*placed, step.part]), 2)
    add_ok[[g for arm, kk, g in exclude.add if arm == holding_arm and kk == k]] = False
    seconds["cd"] += time.perf_counter() - t
    G1, G2 = ga.grasps[base].with_flips(), ga.grasps[step.part].with_flips()
    if k > 1:  # the other hand must clear the holding hand where it sets its part
        gripper = robot.arm(adder).gripper
        add_ok &= clear_of_hold(
            gripper, task, step.part, G2, add_ok, G1.T_part_tcp[hold_grasp], G1.width[hold_grasp]
        )
    counts = {
        "hold_grasps": int(hold_ok.sum()),
        "add_grasps": int(add_ok.sum()),
        "poses_tried": 0,
        "pairs_tried": 0,
    }
    if not hold_ok.any() or not add_ok.any():
        blocked = base if not hold_ok.any() else step.part
        return _fail(
            "no grasp clear of the table and the parts", k, holding_arm, counts, seconds, t0, blocked
        )

    # pick-up, once per grasp (the start poses do not depend on the assembly pose): IK at the
    # grasp and at the stand-off above it, the stand-off clear of the table and the parts
    t = time.perf_counter()
    add_idx, q_pick_add, q_pre_add = pick_configs(
        task, robot, model, adder, step.part, np.flatnonzero(add_ok), G2, rng
    )
    hold_idx = rng.permutation(np.flatnonzero(hold_ok))  # seeded: backtracking sees varied grasps
    tiers = None
    q_pick_hold = q_pre_hold = np.zeros((len(hold_idx), robot.dof))
    if k == 1:
        hold_idx, q_pick_hold, q_pre_hold = pick_configs(
            task, robot, model, holding_arm, base, hold_idx, G1, rng
        )
        if len(task.steps) > 1 and len(hold_idx):
            rank, score, blocked = _rank_holds(
                task, robot, ga, model, holding_arm, hold_idx, G1, rng, gravity
            )
            if blocked is not None:
                reason = f"no grasp of {blocked} that works in the assembly can be taken where it starts"
                return _fail(reason, k, holding_arm, counts, seconds, t0, blocked)
            rank = rank[score[rank] >= 0]  # the others leave some later part no way in
            hold_idx, q_pick_hold, q_pre_hold = hold_idx[rank], q_pick_hold[rank], q_pre_hold[rank]
            if not len(hold_idx):
                reason = "no holding grasp leaves the other hand a way to every later part"
                return _fail(reason, k, holding_arm, counts, seconds, t0)
            best = np.flatnonzero(score[rank] == score[rank].max())
            if len(best) < len(hold_idx):  # the best holding grasps at every pose first
                tiers = [best, np.arange(len(hold_idx))]
    seconds["ik"] += time.perf_counter() - t
    tiers = tiers or [np.arange(len(hold_idx))]
    if not len(add_idx) or not len(hold_idx):
        blocked = base if not len(hold_idx) else step.part
        return _fail("no grasp reachable at the start poses", k, holding_arm, counts, seconds, t0, blocked)

    table = [Obstacle.table(robot.config.table)]
    on_table = [
        Obstacle.part(p.part, task.T_world_start(p.name, h)) for p in task.parts if p.name not in placed
    ]
    # the scenes, built once: the carried parts' poses are given per configuration below
    held_loads = [Attachment(holding_arm, task.part(n).part, np.eye(4)) for n in placed]
    alone = FastChecker(robot, model, table, held_loads)
    both = FastChecker(
        robot, model, table, [*held_loads, Attachment(adder, task.part(step.part).part, np.eye(4))]
    )
    fetching = FastChecker(robot, model, table + on_table, held_loads)
    # at the insertion the added part touches its mate and the gripper is near it (both checked
    # as boxes in the G-A space): there the arms are checked against each other and the rest
    # (with a margin: the insertion ends where the holder really holds the part, within the
    # IK tolerance of this configuration)
    inserting = FastChecker(
        robot, model, table, held_loads, margin=INSERT_MARGIN, skip_links=sorted(gripper_links(robot, adder))
    )
    T_asm_add = task.T_asm_part(step.part)
    offset = np.eye(4)
    offset[:3, 3] = step.removal * step.insert_distance  # pre-insertion, in the assembly frame
    bad_pairs = {(pp, g1, g2) for arm, kk, pp, g1, g2 in exclude.pairs if arm == holding_arm and kk == k}
    for tier, p in ((tier, p) for tier in tiers for p in poses):
        hidx = hold_idx[tier]
        if time.perf_counter() > deadline:
            return _fail("out of time choosing the assembly pose", k, holding_arm, counts, seconds, t0)
        counts["poses_tried"] += 1
        T_asm = ga.assembly.T_world_asm[p]
        t = time.perf_counter()
        hold = ik.solve(
            robot, holding_arm, ("hold", base, p), G1, hidx, lambda g, T=T_asm: T @ G1.T_part_tcp[g], rng
        )
        key = (step.part, p)
        ins = ik.solve(
            robot,
            adder,
            ("insert", *key),
            G2,
            add_idx,
            lambda g, T=T_asm: T @ T_asm_add @ G2.T_part_tcp[g],
            rng,
            config=SEAT_IK,  # where the part is seated: to the precision of the insertion's end
        )
        pre = ik.solve(
            robot,
            adder,
            ("pre", *key),
            G2,
            add_idx,
            lambda g, T=T_asm: T @ offset @ T_asm_add @ G2.T_part_tcp[g],
            rng,
            seed=lambda g, key=key: ik.q(adder, ("insert", *key), g),
        )
        seconds["ik"] += time.perf_counter() - t
        h_ok = np.flatnonzero(hold.success)
        if len(h_ok):  # the holding arm gets there first, the other arm still at home
            t = time.perf_counter()
            T_held = np.stack(
                [invert(G1.T_part_tcp[hidx[h_ok]]) @ task.T_asm_part(n) for n in placed], axis=1
            )
            h_ok = h_ok[alone.valid(hold.q[h_ok], T_held, {holding_arm: G1.width[hidx[h_ok]]})]
            seconds["cd"] += time.perf_counter() - t
        a_ok = np.flatnonzero(
            ins.success & pre.success & (np.abs(pre.q - ins.q).max(axis=1) < 0.5)
        )  # no flip on the way in
        if not len(h_ok) or not len(a_ok):
            continue
        # pairs: both arms together, each carrying its load, clear of each other and of the
        # table, at the pre-insertion, at the insertion and with the other arm at its stand-off
        t = time.perf_counter()
        i, j = (a.ravel() for a in np.meshgrid(h_ok, a_ok, indexing="ij"))
        if bad_pairs:
            keep = [
                (int(p), int(a), int(b)) not in bad_pairs for a, b in zip(hidx[i], add_idx[j], strict=True)
            ]
            i, j = i[np.array(keep, dtype=bool)], j[np.array(keep, dtype=bool)]
        g1, g2 = hidx[i], add_idx[j]
        q = hold.q[i].copy()
        q[:, robot.arm_columns[adder]] = pre.q[j][:, robot.arm_columns[adder]]
        q_ins = q.copy()
        q_ins[:, robot.arm_columns[adder]] = ins.q[j][:, robot.arm_columns[adder]]
        q_off = hold.q[i].copy()
        q_off[:, robot.arm_columns[adder]] = q_pre_add[j][:, robot.arm_columns[adder]]
        T_load = np.stack(
            [invert(G1.T_part_tcp[g1]) @ task.T_asm_part(n) for n in placed] + [invert(G2.T_part_tcp[g2])],
            axis=1,
        )

        checks = (both, fetching, inserting)
        widths = (G1.width[g1], G2.width[g2])
        if order == 2:  # every feasible pair at once
            ok = _pairs_ok(np.arange(len(i)), (q, q_off, q_ins), T_load, widths, checks, counts, holding_arm)
        else:  # a holding grasp at a time, against every assembling grasp
            ok = np.zeros(0, dtype=np.int64)
            for h in np.unique(i):
                rows = np.flatnonzero(i == h)
                ok = _pairs_ok(rows, (q, q_off, q_ins), T_load, widths, checks, counts, holding_arm)
                if len(ok):
                    break
        seconds["cd"] += time.perf_counter() - t
        if not len(ok):
            continue
        f = ok[0]
        seconds["total"] = time.perf_counter() - t0
        return StepChoice(
            "solved",
            "",
            k,
            holding_arm,
            int(p),
            T_asm,
            int(g1[f]),
            int(g2[f]),
            q_pick_hold[tier][i[f]] if k == 1 else np.zeros(0),
            q[f],
            q_ins[f],
            q_pick_add[j[f]],
            q_pre_hold[tier][i[f]] if k == 1 else np.zeros(0),
            q_pre_add[j[f]],
            counts,
            seconds,
        )
    out = _fail(f"no assembly pose of {len(poses)} works for both hands", k, holding_arm, counts, seconds, t0)
    return dataclasses.replace(out, retry=True)


#: Poses per later step on which the holding grasps are ranked.
RANK_POSES = 16


def _rank_holds(
    task: Task,
    robot: Robot,
    ga: GASpace,
    model: SphereModel,
    arm: str,
    idx: np.ndarray,
    grasps,
    rng: np.random.Generator,
    gravity: bool,
) -> tuple[np.ndarray, np.ndarray, str | None]:
    """An order of the holding grasps ``idx``, best first: the holding hand keeps its grasp for
    every step, so prefer the grasps that leave the other hand a way to every later part
    (grasps of it it can take from the table, clear of the holding hand in the assembly, see
    :func:`clear_of_hold`; the larger their share, the better), then the grasps the
    arm can take to the most later steps (IK at a seeded sample of each step's allowed poses),
    then to the most of those poses; a stable sort keeps the seeded order among equals.
    Returns the order, each grasp's room score (the first key), and the first later part the
    other arm cannot take for the assembly at all, if any (then nothing is ranked)."""
    names = [p.name for p in task.parts]
    gripper = robot.arm(arm).gripper
    open_for = np.zeros(len(idx), dtype=np.int64)
    reach = []
    for k in range(2, len(task.steps) + 1):
        part = task.steps[k - 1].part
        h = robot.config.table.height
        add = np.tile(
            ga.free_in_assembly(part, names[: names.index(part) + 1]) & ga.free_at_start(part, h), 2
        )
        G2 = ga.grasps[part].with_flips()
        takeable = pick_configs(task, robot, model, _other(arm), part, np.flatnonzero(add), G2, rng)[0]
        if not len(takeable):
            return np.arange(len(idx)), np.zeros(len(idx), dtype=np.int64), part
        add = np.isin(np.arange(len(add)), takeable)
        clear = np.array(
            [
                clear_of_hold(gripper, task, part, G2, add, grasps.T_part_tcp[g], grasps.width[g]).sum()
                for g in idx
            ]
        )
        # a step with none clear rules a grasp out; otherwise more room counts, in tenths
        open_for += np.where(clear > 0, 1 + (10 * clear) // max(1, int(add.sum())), -100)
        poses = ga.assembly.for_step(task, k) if gravity else np.arange(len(ga.assembly))
        if not len(poses):  # the step fails anyway, with its own reason
            return np.arange(len(idx)), np.zeros(len(idx), dtype=np.int64), None
        poses = rng.choice(poses, min(RANK_POSES, len(poses)), replace=False)
        T = ga.assembly.T_world_asm[poses][:, None] @ grasps.T_part_tcp[idx][None]
        ok = solve_ik(robot, arm, T.reshape(-1, 4, 4), rng=rng, config=SCREEN_IK).success
        reach.append(ok.reshape(len(poses), len(idx)).sum(axis=0))
    reach = np.array(reach)
    steps, poses = (reach > 0).sum(axis=0), reach.sum(axis=0)
    return np.lexsort((-poses, -steps, -open_for)), open_for, None


def clear_of_hold(
    gripper, task: Task, part: str, grasps, candidates: np.ndarray, T_asm_hold: Array, width: float
) -> np.ndarray:
    """``(g,) bool``: the grasps of ``part`` (among ``candidates``) whose hand, open by the
    approach margin, clears the holding hand (grasp ``T_asm_hold`` of the base, jaws at
    ``width``) all along the part's insertion, in the assembly frame."""
    out = np.zeros(len(grasps), dtype=bool)
    if not candidates.any():
        return out
    boxes = gripper_boxes(gripper, np.array([width]), 0.0)[0]
    hold = ConvexSet(
        [trimesh.creation.box(2 * half, T_asm_hold @ make_pose(np.eye(3), centre)) for centre, half in boxes]
    )
    rows = np.flatnonzero(candidates)
    along = insertion_poses(task, part)  # all the way in
    out[rows] = hands_free(
        gripper, grasps.T_part_tcp[rows], grasps.width[rows], hold, T_world_frame=along
    ).all(axis=0)
    return out


#: Where along its insertion a part (and the hand carrying it) is checked: fractions of the
#: insertion distance, from seated (0) to the pre-insertion offset (1).
ALONG = (0.0, 0.25, 0.5, 0.75, 1.0)


def insertion_poses(task: Task, part: str) -> Array:
    """``(len(ALONG), 4, 4)``: the part's poses along its insertion, assembly frame."""
    step = next(s for s in task.steps if s.part == part)
    T = np.repeat(step.T_asm_part[None], len(ALONG), axis=0)
    T[:, :3, 3] += np.outer(ALONG, step.removal * step.insert_distance)
    return T


def clear_of_insertions(ga: GASpace, task: Task, gripper, grasps) -> np.ndarray:
    """``(g,) bool``: holding grasps of the base (with their flipped copies) whose hand clears
    every later part along its whole insertion (the holding hand keeps its grasp throughout)."""
    pieces = [
        moved(piece, T)
        for s in task.steps
        for T in insertion_poses(task, s.part)
        for piece in task.part(s.part).part.pieces
    ]
    return hands_free(gripper, grasps.T_part_tcp, grasps.width, ConvexSet(pieces))[0]


def _pairs_ok(
    rows: np.ndarray, qs: tuple, T_load: Array, widths: tuple, checks: tuple, counts: dict, holder: str
) -> np.ndarray:
    """The rows (pairs) valid at the pre-insertion (both arms carrying, the jaws at the grasps'
    widths), with the other arm at its stand-off (jaws open by the approach margin), and at
    the insertion."""
    (q, q_off, q_ins), (w_hold, w_add), (both, fetching, inserting) = qs, widths, checks
    adder = _other(holder)
    counts["pairs_tried"] += len(rows)
    ok = both.valid(q[rows], T_load[rows], {holder: w_hold[rows], adder: w_add[rows]})
    r = rows[ok]
    ok[ok] = fetching.valid(q_off[r], T_load[r, :-1], {holder: w_hold[r], adder: w_add[r] + 2 * OPEN_MARGIN})
    r = rows[ok]
    ok[ok] = inserting.valid(q_ins[r], T_load[r, :-1], {holder: w_hold[r], adder: w_add[r]})
    return rows[ok]


def pre_grasp(T_grasp: Array) -> Array:
    """The stand-off before a grasp: back along the approach and up, clear of the table."""
    T = T_grasp.copy()
    T[:3, 3] += -T_grasp[:3, 0] * APPROACH + np.array([0.0, 0.0, RISE])
    return T


def pick_configs(
    task: Task,
    robot: Robot,
    model: SphereModel,
    arm: str,
    name: str,
    idx: np.ndarray,
    grasps,
    rng: np.random.Generator,
    T_world_part: Array | None = None,
) -> tuple[np.ndarray, Array, Array]:
    """The grasps of part ``name`` (indices ``idx``) the arm can pick from its start pose (or
    from ``T_world_part``, on the table), with the configurations at the grasp and at the
    stand-off, which must be valid in the scene at the start."""
    h = robot.config.table.height
    T_part = task.T_world_start(name, h) if T_world_part is None else T_world_part
    T_grasp = T_part @ grasps.T_part_tcp[idx]
    pick = solve_ik(robot, arm, T_grasp, rng=rng, config=PICK_IK)
    idx, q_pick, T_grasp = idx[pick.success], pick.q[pick.success], T_grasp[pick.success]
    pre = solve_ik(
        robot,
        arm,
        np.array([pre_grasp(T) for T in T_grasp]).reshape(-1, 4, 4),
        rng=rng,
        seed=q_pick,
        config=SCREEN_IK,
    )
    scene = [Obstacle.table(robot.config.table)] + [
        Obstacle.part(p.part, task.T_world_start(p.name, h)) for p in task.parts if p.name != name
    ]
    ok = pre.success.copy()
    if ok.any():  # the jaws open by the approach margin
        ok[ok] = FastChecker(robot, model, scene).valid(
            pre.q[ok], None, {arm: grasps.width[idx[ok]] + 2 * OPEN_MARGIN}
        )
    if ok.any():  # at the grasp the arm (but the gripper, checked as boxes) clears everything too
        grasped = Obstacle.part(task.part(name).part, T_part)
        reach = FastChecker(robot, model, [*scene, grasped], skip_links=sorted(gripper_links(robot, arm)))
        ok[ok] = reach.valid(q_pick[ok])
    return idx[ok], q_pick[ok], pre.q[ok]


def _fail(
    reason: str, k: int, side: str, counts: dict, seconds: dict, t0: float, blocked: str | None = None
) -> StepChoice:
    seconds["total"] = time.perf_counter() - t0
    return StepChoice(
        "failed",
        f"step {k} ({side} arm holding): {reason}",
        k,
        side,
        counts=counts,
        seconds=seconds,
        blocked=blocked,
    )


def select_all(
    task: Task,
    robot: Robot,
    ga: GASpace,
    model: SphereModel,
    *,
    rng: np.random.Generator,
    arms: tuple[str, ...] = ("left", "right"),
    max_backtracks: int = 10,
    exclude: Exclusions | None = None,
    max_poses: int | None = None,
    order: int = 2,
    gravity: bool = True,
    deadline: float = math.inf,
    spent: Callable[[StepChoice], None] | None = None,
    ik: IkCache | None = None,
) -> list[StepChoice]:
    """Choices for every step: each holding arm in turn; when a later step has no choice, back
    to step 1 with that holding grasp excluded (as is all that ``exclude`` names). Returns the
    steps' choices (all solved), or the choices of the failed attempt that got furthest,
    ending with its failure. ``spent(choice)`` sees every step choice made, kept or not (for
    timing and counts)."""
    exclude = exclude or Exclusions()
    spent = spent or (lambda _choice: None)
    last: list[StepChoice] = []
    options = {
        "max_poses": max_poses,
        "order": order,
        "gravity": gravity,
        "deadline": deadline,
        "ik": ik or IkCache(),
    }
    for arm in arms if task.holding_arm is None else (task.holding_arm,):
        excluded = exclude
        for _ in range(max_backtracks):
            first = select_step(task, robot, ga, model, 1, arm, rng=rng, exclude=excluded, **options)
            spent(first)
            chosen = [first]
            while chosen[-1].status == "solved" and len(chosen) < len(task.steps):
                k = len(chosen) + 1
                chosen.append(
                    select_step(
                        task,
                        robot,
                        ga,
                        model,
                        k,
                        arm,
                        rng=rng,
                        hold_grasp=first.hold_grasp,
                        exclude=excluded,
                        **options,
                    )
                )
                spent(chosen[-1])
            if len(chosen) > len(last):  # report the attempt that got furthest (the first on a tie)
                last = chosen
            if chosen[-1].status == "solved" or time.perf_counter() > deadline:
                return chosen
            if first.status != "solved":
                break  # no holding grasp left for this arm
            excluded = excluded.adding(hold=[(arm, first.hold_grasp)])
    return last
