"""Choosing how a step is done (the paper's "assembly pose and IK" stage): an assembly pose
that gravity allows, a grasp for each hand that is clear of the table and the parts at the
start and in the assembly, IK for pick-up, pre-insertion and insertion, and a pair of grasps
whose two arms are clear of each other; backtracking over the holding grasp when a later step
has no choice."""

from __future__ import annotations

import hashlib
import math
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field, replace

import numpy as np

from ..geometry import Array
from ..plan import StepCounts
from ..robot import ARMS
from ._context import Setting, StepContext
from ._ikcache import IkCache
from ._stages import (
    PairSet,
    Status,
    StepPickUps,
    grasp_candidates,
    pair_set,
    pick_ups_for_step,
    pose_ik,
    screen_poses,
    valid_pairs,
)


@dataclass(frozen=True, eq=False)
class Chosen:
    """What a solved step does. Grasp indices count the grasp set followed by its flipped copy
    (``GraspSet.with_flips``); configurations are planned joint vectors ``(robot.dof,)``."""

    pose: int
    """Index into the assembly space."""
    T_world_asm: Array = field(repr=False)
    hold_grasp: int
    add_grasp: int
    q_assembly: Array = field(repr=False)
    """Both arms at the assembly pose, the added part at its pre-insertion offset."""
    q_insert: Array = field(repr=False)
    """After the insertion."""
    q_pick_add: Array = field(repr=False)
    """The assembling arm at its grasp of the added part ..."""
    q_pre_add: Array = field(repr=False)
    """... and at the stand-off before it."""
    q_pick_hold: Array | None = field(default=None, repr=False)
    """Step 1: the holding arm at its grasp of the base ..."""
    q_pre_hold: Array | None = field(default=None, repr=False)
    """... and at the stand-off before it."""


@dataclass(frozen=True, eq=False)
class StepChoice:
    """How step ``step`` is done (``chosen``), or why it cannot be (``status`` ``"failed"``,
    ``reason``)."""

    status: Status
    reason: str
    step: int
    holding_arm: str
    chosen: Chosen | None = None
    counts: StepCounts = field(default_factory=StepCounts)
    seconds: dict[str, float] = field(default_factory=dict)
    """Time in ``cd`` (collision checks), ``ik`` and ``total`` [s]."""
    blocked: str | None = None
    """The part no grasp could be taken of where it rests, when that is why it failed."""
    retry: bool = False
    """Failed after trying every pose: another round (other IK restarts at the pick-ups) may
    find what this one missed."""
    on_table: bool = False
    """The sub-assembly rests on the table through the step: ``holding_arm`` is the arm that
    does not insert (``chosen.pose`` and ``chosen.hold_grasp`` are -1)."""
    put_down: bool = False
    """After the step the holding hand sets the sub-assembly down where the base was taken from,
    and a hand takes it up again, with another grasp, for the next step."""

    @property
    def solved(self) -> bool:
        return self.status == "solved"


@dataclass(frozen=True)
class Exclusions:
    """What the search must not try again: holding grasps ``(arm, grasp)``, assembling grasps
    ``(arm, step, grasp)`` and pairs ``(arm, step, pose, hold grasp, add grasp)`` (``arm``: the
    holding arm)."""

    hold: frozenset[tuple[str, int]] = frozenset()
    add: frozenset[tuple[str, int, int]] = frozenset()
    pairs: frozenset[tuple[str, int, int, int, int]] = frozenset()

    def adding(self, hold=(), add=(), pairs=()) -> Exclusions:
        return Exclusions(self.hold | set(hold), self.add | set(add), self.pairs | set(pairs))

    def for_step(self, arm: str, k: int) -> tuple[set[int], set[int], set[tuple[int, int, int]]]:
        """Holding grasps, assembling grasps and (pose, hold, add) pairs excluded at step ``k``."""
        return (
            {g for a, g in self.hold if a == arm},
            {g for a, kk, g in self.add if a == arm and kk == k},
            {(p, g1, g2) for a, kk, p, g1, g2 in self.pairs if a == arm and kk == k},
        )


class _Clock:
    """Seconds per process of one step choice, and the results that carry them."""

    def __init__(self, k: int, holding_arm: str) -> None:
        self.k, self.holding_arm = k, holding_arm
        self.t0 = time.perf_counter()
        self.seconds = {"cd": 0.0, "ik": 0.0}

    @contextmanager
    def timing(self, kind: str) -> Iterator[None]:
        t = time.perf_counter()
        try:
            yield
        finally:
            self.seconds[kind] += time.perf_counter() - t

    def _done(self) -> dict[str, float]:
        return {**self.seconds, "total": time.perf_counter() - self.t0}

    def failed(
        self, reason: str, counts: StepCounts | None = None, blocked: str | None = None, retry=False
    ) -> StepChoice:
        return StepChoice(
            status="failed",
            reason=f"step {self.k} ({self.holding_arm} arm holding): {reason}",
            step=self.k,
            holding_arm=self.holding_arm,
            counts=counts or StepCounts(),
            seconds=self._done(),
            blocked=blocked,
            retry=retry,
        )

    def solved(self, chosen: Chosen, counts: StepCounts) -> StepChoice:
        return StepChoice(
            status="solved",
            reason="",
            step=self.k,
            holding_arm=self.holding_arm,
            chosen=chosen,
            counts=counts,
            seconds=self._done(),
        )


@dataclass
class Memory:
    """What the search keeps across its backtracks and rounds: the IK of grasps at poses, and
    (where given) the pose searches that failed, by what they depended on."""

    ik: IkCache
    searched: dict[str, StepChoice] | None = None


def select_step(
    setting: Setting,
    k: int,
    holding_arm: str,
    *,
    rng: np.random.Generator,
    before: Chosen | None = None,
    exclude: Exclusions | None = None,
    deadline: float = math.inf,
    memory: Memory | None = None,
) -> StepChoice:
    """Choose pose, grasps and configurations for step ``k`` (1-based) with ``holding_arm``
    holding the base; a later step is given the choice of the step ``before``, whose holding
    grasp it keeps and from whose pose it carries the sub-assembly on. What
    ``exclude`` names is not tried. Past ``deadline`` (``time.perf_counter()``) the search gives
    up with that reason. Each call draws from its own streams spawned from ``rng`` (so a call's
    choice does not depend on how many numbers earlier calls drew). ``memory.searched`` keeps
    the pose searches that failed (kept across rounds, as ``memory.ik`` is): one met again with
    the same pick-ups and exclusions would fail the same way (its IK is cached, its checks
    exact), so it fails at once and asks for no further round."""
    memory = memory or Memory(IkCache(setting.robot))
    searched = memory.searched
    hold_grasp = before.hold_grasp if before is not None else None
    ctx, clock = StepContext(setting, k, holding_arm), _Clock(k, holding_arm)
    ex_hold, ex_add, bad_pairs = (exclude or Exclusions()).for_step(holding_arm, k)
    poses = setting.allowed_poses(k)
    if not len(poses):
        return clock.failed(_no_pose_reason(setting, k))
    with clock.timing("cd"):
        cand = grasp_candidates(ctx, ex_hold, ex_add, hold_grasp)
    counts = StepCounts(hold_grasps=int(cand.hold.sum()), add_grasps=int(cand.add.sum()))
    if cand.status == "failed":
        return clock.failed(cand.reason, counts, cand.blocked)
    pick_rng, pose_rng = rng.spawn(2)  # the poses' IK draws do not shift with the pick-ups'
    with clock.timing("ik"):
        picks = pick_ups_for_step(ctx, cand, pick_rng)
    if picks.status == "failed":
        return clock.failed(picks.reason, counts, picks.blocked)
    key = _search_key(k, holding_arm, hold_grasp, picks, (ex_hold, ex_add, bad_pairs))
    if searched is not None and key in searched:
        return replace(
            searched[key],
            reason=f"{searched[key].reason} (a further round would search the same again)",
            counts=counts,
            seconds=clock._done(),
            retry=False,
        )
    q_held = before.q_insert if before is not None else None
    search = _PoseSearch(ctx, picks, bad_pairs, memory.ik, pose_rng, clock, q_held)
    choice = search.run(poses, deadline, counts)
    if searched is not None and choice.retry:
        searched[key] = choice
    return choice


def _no_pose_reason(setting: Setting, k: int) -> str:
    """Why step ``k`` has no assembly pose to try."""
    n = len(setting.ga.assembly)
    if k == 1 and setting.config.first_poses:
        return (
            f"none of the assembly poses step 1 may use ({_listed(setting.config.first_poses)} of "
            f"the {n}) keeps the placed parts seated"
        )
    why = setting.ga.assembly.why_none_seated(setting.task, k)
    return (
        f"no assembly pose keeps the placed parts seated (their gravity thresholds exclude every "
        f"orientation of the {n} poses): {why}"
    )


def _search_key(k: int, arm: str, hold_grasp: int | None, picks: StepPickUps, exclusions) -> str:
    """What a failed pose search depends on beyond the cached IK: the step, the arm, the holding
    grasp, the exclusions and the pick-ups (the grasps with their configurations, and the
    grasps of each tier of holding grasps; not their order, as a search that fails has tried
    them all)."""
    assert picks.add is not None and picks.hold is not None
    tiers = [sorted(picks.hold.idx[t].tolist()) for t in picks.tiers]
    h = hashlib.sha256(repr((k, arm, hold_grasp, [sorted(e) for e in exclusions], tiers)).encode())
    for p in (picks.add, picks.hold):
        order = np.argsort(p.idx, kind="stable")
        for a in p:
            h.update(np.ascontiguousarray(a[order]).tobytes())
    return h.hexdigest()


def _listed(values: tuple[int, ...], most: int = 8) -> str:
    shown = ", ".join(str(v) for v in values[:most])
    return shown + (f" and {len(values) - most} more" if len(values) > most else "")


class _PoseSearch:
    """The assembly poses of a step in turn (each tier of holding grasps over every pose): IK at
    the pose, then the pairs, until one is valid."""

    def __init__(
        self,
        ctx: StepContext,
        picks: StepPickUps,
        bad_pairs,
        ik: IkCache,
        rng,
        clock: _Clock,
        q_held: Array | None = None,
    ):
        assert picks.add is not None and picks.hold is not None
        self.ctx, self.add, self.hold, self.tiers = ctx, picks.add, picks.hold, picks.tiers
        self.bad_pairs, self.ik, self.rng, self.clock = bad_pairs, ik, rng, clock
        self.q_held = q_held

    def run(self, poses: np.ndarray, deadline: float, counts: StepCounts) -> StepChoice:
        """The first tier with a valid pair at some pose: of that pose and up to
        ``compare_poses`` more that put gravity the same way through the parts (other
        positions, turns about the vertical: the seats alike), the pair whose arms get through
        the step soonest."""
        for tier in self.tiers:
            for chunk in _chunks(poses):
                with self.clock.timing("ik"):  # batched: the poses no holding grasp reaches drop out
                    live = screen_poses(self.ctx, chunk, self.hold.idx[tier], self.add.idx, self.ik, self.rng)
                counts = replace(counts, poses_screened=counts.poses_screened + len(chunk))
                for p in live:
                    if time.perf_counter() > deadline:
                        return self.clock.failed("out of time choosing the assembly pose", counts)
                    found, counts = self._at_pose(int(p), tier, counts)
                    if found is not None:
                        best, counts = self._soonest_alike(found, poses, tier, counts)
                        return self.clock.solved(best[1], replace(counts, chosen_from=best[2]))
        return self.clock.failed(f"no assembly pose of {len(poses)} works for both hands", counts, retry=True)

    def _soonest_alike(self, found, poses: np.ndarray, tier: np.ndarray, counts: StepCounts):
        """Of ``found`` (at its pose) and the pairs at up to ``compare_poses`` of ``poses`` that
        put gravity the same way through the parts (the world's up the same in the assembly
        frame), the soonest of those that are not doubtful (:meth:`_doubtful`)."""
        s = self.ctx.setting
        up = s.ga.assembly.T_world_asm[:, 2, :3]
        p0 = found[1].pose
        alike = poses[(poses != p0) & np.all(np.abs(up[poses] - up[p0]) < 1e-6, axis=1)]
        alike = alike[: s.config.compare_poses]
        if not len(alike):
            return found, counts
        with self.clock.timing("ik"):
            live = screen_poses(self.ctx, alike, self.hold.idx[tier], self.add.idx, self.ik, self.rng)
        counts = replace(counts, poses_screened=counts.poses_screened + len(alike))
        best = found
        for p in live:
            other, counts = self._at_pose(int(p), tier, counts, beat=best[0])
            if other is not None and other[0] < best[0]:
                best = other
        return best, counts

    def _at_pose(
        self, p: int, tier: np.ndarray, counts: StepCounts, beat: tuple[bool, float] | None = None
    ) -> tuple[tuple[tuple[bool, float], Chosen, tuple[int, int]] | None, StepCounts]:
        """Pose ``p`` with the holding grasps of ``tier``: where a pair is valid, the soonest of
        the first one's holding grasp (both selection orders the same) that is not doubtful (any,
        where all are), its key (doubtful, how soon [s]), and how many holding and assembling
        grasps the valid pairs use. Given a key to ``beat``, a pose none of whose pairs could
        (valid or not) is left before its pairs are checked."""
        counts = replace(counts, poses_tried=counts.poses_tried + 1)
        with self.clock.timing("ik"):
            pik = pose_ik(self.ctx, p, self.hold.idx[tier], self.add.idx, self.ik)
        if not len(pik.hold_rows) or not len(pik.add_rows):
            return None, counts
        with self.clock.timing("cd"):
            pairs = pair_set(self.ctx, p, pik, self.hold.idx[tier], self.add, self.bad_pairs)
            if beat is not None and not self._may_beat(pairs, tier, beat):
                return None, counts
            ok, tried = valid_pairs(self.ctx, pairs)
        counts = replace(counts, pairs_tried=counts.pairs_tried + tried)
        if not len(ok):
            return None, counts
        used = (len(np.unique(pairs.g1[ok])), len(np.unique(pairs.g2[ok])))
        rows = ok[pairs.i[ok] == pairs.i[ok[0]]]
        cost, doubtful = self._seconds(pairs, rows, tier), self._doubtful(pairs, rows, tier)
        f = int(np.lexsort((cost, doubtful))[0])
        key = (bool(doubtful[f]), float(cost[f]))
        return (key, self._chosen(p, pairs, int(rows[f]), tier), used), counts

    def _may_beat(self, pairs: PairSet, tier: np.ndarray, beat: tuple[bool, float]) -> bool:
        """Some pair of ``pairs`` has a key below ``beat`` (so the pose's choice might)."""
        rows = np.arange(len(pairs.i))
        if not len(rows):
            return False
        cost, doubtful = self._seconds(pairs, rows, tier), self._doubtful(pairs, rows, tier)
        f = int(np.lexsort((cost, doubtful))[0])
        return (bool(doubtful[f]), float(cost[f])) < beat

    def _doubtful(self, pairs: PairSet, rows: np.ndarray, tier: np.ndarray) -> np.ndarray:
        """Per pair of ``rows``: the holding arm ends the step, before a later one, with a joint
        nearer its limit than ``joint_room``, or a hand's stand-off and grasp lie on two sides of
        a flip (a joint changes by more than ``max_approach_flip``)."""
        robot, config = self.ctx.setting.robot, self.ctx.setting.config
        cols = robot.arm_columns[self.ctx.holding_arm]
        q = pairs.q_ins[rows][:, cols]
        room = np.minimum(q - robot.lower[cols], robot.upper[cols] - q).min(axis=1)

        def flips(q_pre: Array, q_pick: Array) -> np.ndarray:
            return np.abs(q_pre - q_pick).max(axis=1) > config.max_approach_flip

        j = pairs.j[rows]
        carries_on = self.ctx.k < self.ctx.setting.held_steps  # a later carry needs the room
        doubtful = ((room < config.joint_room) & carries_on) | flips(self.add.q_pre[j], self.add.q_pick[j])
        if self.ctx.first:
            i = pairs.i[rows]
            doubtful |= flips(self.hold.q_pre[tier][i], self.hold.q_pick[tier][i])
        return doubtful

    def _seconds(self, pairs: PairSet, rows: np.ndarray, tier: np.ndarray) -> Array:
        """Per pair of ``rows``, how long its arms take to get through the step's moves at their
        joints' speeds (the slowest joint of each straight move): the assembling arm from home to
        its stand-off, to the pre-insertion and from the insertion home; the holding arm from its
        stand-off over the base (step 1) or from the last step's pose (given) to this one."""
        robot = self.ctx.setting.robot
        adder, holder = robot.arm_columns[self.ctx.adder], robot.arm_columns[self.ctx.holding_arm]

        def seconds(a: Array, b: Array, cols: np.ndarray) -> Array:
            return np.max(np.abs(a[..., cols] - b[..., cols]) / robot.velocity[cols], axis=-1)

        off, pre, ins = pairs.q_off[rows], pairs.q[rows], pairs.q_ins[rows]
        cost = seconds(off, robot.home, adder) + seconds(pre, off, adder) + seconds(ins, robot.home, adder)
        start = self.hold.q_pre[tier][pairs.i[rows]] if self.ctx.first else self.q_held
        if start is not None:
            cost = cost + seconds(pre, start, holder)
        return cost

    def _chosen(self, p: int, pairs: PairSet, f: int, tier: np.ndarray) -> Chosen:
        first, row = self.ctx.first, pairs.i[f]
        return Chosen(
            pose=p,
            T_world_asm=self.ctx.setting.ga.assembly.T_world_asm[p],
            hold_grasp=int(pairs.g1[f]),
            add_grasp=int(pairs.g2[f]),
            q_assembly=pairs.q[f],
            q_insert=pairs.q_ins[f],
            q_pick_add=self.add.q_pick[pairs.j[f]],
            q_pre_add=self.add.q_pre[pairs.j[f]],
            q_pick_hold=self.hold.q_pick[tier][row] if first else None,
            q_pre_hold=self.hold.q_pre[tier][row] if first else None,
        )


#: Poses are screened (IK batched over them) this many at a time, then doubling up to
#: :data:`MAX_CHUNK`: an easy step pays for a few, a hard one for few calls.
FIRST_CHUNK, MAX_CHUNK = 4, 256


def _chunks(poses: np.ndarray) -> Iterator[np.ndarray]:
    start, size = 0, FIRST_CHUNK
    while start < len(poses):
        yield poses[start : start + size]
        start, size = start + size, min(2 * size, MAX_CHUNK)


def select_all(
    setting: Setting,
    *,
    rng: np.random.Generator,
    arms: tuple[str, ...] = ARMS,
    exclude: Exclusions | None = None,
    deadline: float = math.inf,
    spent: Callable[[StepChoice], None] | None = None,
    memory: Memory | None = None,
) -> list[StepChoice]:
    """Choices for every step: each holding arm in turn (the task's, if it names one); when a
    later step has no choice, back to step 1 with that holding grasp excluded (as is all that
    ``exclude`` names), at most ``config.max_backtracks`` times per arm. Returns the steps'
    choices (all solved), or the choices of the failed attempt that got furthest, ending with
    its failure. ``spent(choice)`` sees every step choice made, kept or not; ``memory`` as
    :func:`select_step` takes it."""
    exclude, spent = exclude or Exclusions(), spent or (lambda _c: None)
    memory = memory or Memory(IkCache(setting.robot))
    task = setting.task
    last: list[StepChoice] = []
    for arm in arms if task.holding_arm is None else (task.holding_arm,):
        chosen, furthest = _held_by(setting, arm, exclude, rng, deadline, spent, memory)
        if chosen is not None:
            return chosen
        if len(furthest) > len(last):  # report the attempt that got furthest (the first on a tie)
            last = furthest
    return last


def held_by(
    setting: Setting,
    arm: str,
    *,
    rng: np.random.Generator,
    exclude: Exclusions,
    deadline: float = math.inf,
    spent: Callable[[StepChoice], None] | None = None,
    memory: Memory | None = None,
) -> list[StepChoice]:
    """:func:`select_all` for one holding ``arm``: the steps' choices, or the attempt that got
    furthest, ending with its failure."""
    memory = memory or Memory(IkCache(setting.robot))
    chosen, furthest = _held_by(setting, arm, exclude, rng, deadline, spent or (lambda _c: None), memory)
    return chosen if chosen is not None else furthest


def _held_by(setting, arm, exclude, rng, deadline, spent, memory: Memory):
    """Attempts with ``arm`` holding, backing up to the first held step with another holding
    grasp: the attempt that solves every step (or the one under way when the time ran out), or
    ``None``; and the attempt that got furthest."""
    last: list[StepChoice] = []
    excluded = exclude
    for _ in range(setting.config.max_backtracks):
        chosen = _one_attempt(setting, arm, excluded, rng, deadline, spent, memory)
        if len(chosen) > len(last):
            last = chosen
        if chosen[-1].solved or time.perf_counter() > deadline:
            return chosen, last
        first = chosen[0]
        if not first.solved or first.chosen is None:
            break  # no holding grasp left for this arm
        like = grasps_like(setting, first.chosen.hold_grasp)
        excluded = excluded.adding(hold=[(arm, int(g)) for g in like])
    return None, last


def grasps_like(setting: Setting, g: int) -> np.ndarray:
    """The base's grasps like grasp ``g`` (itself included): the TCP within
    ``config.backtrack_apart`` of its TCP and turned from it by less than
    ``config.backtrack_apart_deg``."""
    c = setting.config
    T = setting.grasps[setting.task.base.name].T_part_tcp
    near = np.linalg.norm(T[:, :3, 3] - T[g, :3, 3], axis=1) <= c.backtrack_apart
    cos = (np.einsum("nij,ij->n", T[:, :3, :3], T[g, :3, :3]) - 1.0) / 2.0  # of the turn between
    turned = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))
    return np.union1d(np.flatnonzero(near & (turned < c.backtrack_apart_deg)), [g])


def _one_attempt(setting, arm, exclude, rng, deadline, spent, memory: Memory) -> list[StepChoice]:
    """Step 1 (or the step at which the hand takes the sub-assembly from the table), then every
    later step with its holding grasp, until one fails."""
    k0 = setting.first_held
    first = select_step(setting, k0, arm, rng=rng, exclude=exclude, deadline=deadline, memory=memory)
    spent(first)
    chosen = [first]
    while chosen[-1].solved and k0 + len(chosen) <= setting.held_steps:
        assert first.chosen is not None
        c = select_step(
            setting,
            k0 + len(chosen),
            arm,
            rng=rng,
            before=chosen[-1].chosen,
            exclude=exclude,
            deadline=deadline,
            memory=memory,
        )
        spent(c)
        chosen.append(c)
    return chosen
