"""Both arms at once. The search plans one arm at a time; afterwards each fetch (an arm's
transit, approach, grasp and lift of its next part, which touch nothing of the other arm's)
starts as early as its own arm allows, while the other arm still moves: at the earliest of a
few start times at which the two arms and what they carry stay apart (the robot's sphere
model, as the search checks), the fetching arm misses each part the other arm has yet to take
off the table, and never before the other arm's last release (the fetch was planned with
those parts where the other arm left them). So does each carry of the sub-assembly to the next
step's assembly pose, never before the other hand has backed off the part it placed (its
retreat is a straight move off that part): while that hand goes home. Everything else waits
for all before it, as planned. The segments are then cut wherever either arm's segment starts
or ends; each piece holds both arms' joints, with the other arm's kind in ``also``."""

from __future__ import annotations

import functools
import itertools
from dataclasses import dataclass, replace

import numpy as np

from ..collision import Attachment, FastChecker, Obstacle, SphereModel
from ..geometry import Array
from ..plan import Kind, Plan, Segment
from ..robot import ARMS, Robot
from ._context import other_arm

#: The kinds of segment a fetch is made of.
FETCH = frozenset({Kind.TRANSIT, Kind.APPROACH, Kind.GRASP, Kind.LIFT})
#: The start times tried for a fetch, as shares of how far it could be brought forward
#: (earliest first; 1: where the plan had it).
STARTS = tuple(np.linspace(0.0, 1.0, 9))


@dataclass(frozen=True)
class _Block:
    """Consecutive segments of one arm: a fetch, a carry of the sub-assembly to the next step's
    pose, or a run that waits for all before it."""

    arm: str
    segments: tuple[tuple[int, Segment], ...]
    """With each segment's index in the plan."""
    fetch: bool
    carry: bool = False

    @property
    def early(self) -> bool:
        """May it start before all before it have ended?"""
        return self.fetch or self.carry

    @property
    def duration(self) -> float:
        return float(self.segments[-1][1].times[-1] - self.segments[0][1].times[0])

    def at(self, start: float) -> list[tuple[int, Segment]]:
        """The segments shifted to begin at ``start``."""
        shift = start - float(self.segments[0][1].times[0])
        return [(k, s.timed(s.times + shift, s.q)) for k, s in self.segments]


class _Checks:
    """The robot's fast checkers: the arms and their loads against each other, and one arm and
    its loads against parts on the table with the other arm's links left out."""

    def __init__(self, plan: Plan, model: SphereModel):
        robot = plan.robot
        self.plan, self.both = plan, FastChecker(robot, model)
        self.without = {arm: FastChecker(robot, model, skip_links=_arm_links(robot, arm)) for arm in ARMS}


def together(plan: Plan, robot: Robot, model: SphereModel) -> Plan:
    """``plan`` with each fetch moved as early as it can go (see the module's text); the plan
    itself where nothing moves earlier or where a segment moves a joint of neither arm."""
    if plan.status != "solved" or not plan.segments or _moves_shared_joints(plan, robot):
        return plan
    blocks = _blocks(plan)
    checks = _Checks(plan, model)
    placed: list[tuple[_Block, float]] = []
    own_end: dict[str, float] = dict.fromkeys(ARMS, 0.0)
    for block in blocks:
        latest = max((start + b.duration for b, start in placed), default=0.0)
        start = latest
        if block.early:
            other = _timeline(placed, other_arm(block.arm))
            lo = max(own_end[block.arm], _last_release(other) if block.fetch else _last_retreat(other))
            for share in STARTS:
                tau = lo + share * (latest - lo)
                if tau >= latest or _clear(block.at(tau), other, checks, latest):
                    start = tau
                    break
        placed.append((block, start))
        own_end[block.arm] = start + block.duration
    if all(start == float(b.segments[0][1].times[0]) for b, start in placed):
        return plan
    return replace(plan, segments=tuple(_pieces(placed, robot)))


def _moves_shared_joints(plan: Plan, robot: Robot) -> bool:
    shared = np.setdiff1d(np.arange(robot.dof), np.concatenate([robot.arm_columns[a] for a in ARMS]))
    return any(np.ptp(s.q[:, shared], axis=0).max(initial=0.0) > 0 for s in plan.segments)


def _blocks(plan: Plan) -> list[_Block]:
    """The plan's segments as blocks: an arm's run of segments opens with a fetch when its
    first segments are fetch kinds (assembly steps only, not a regrasp before them), with a
    carry when it is the transfer of the sub-assembly that opens a later step."""
    blocks: list[_Block] = []
    base = plan.task.base.name
    for k, seg in enumerate(plan.segments):
        last = blocks[-1] if blocks else None
        same_run = last is not None and last.arm == seg.arm
        fetch = (
            seg.step >= 1
            and (seg.kind in FETCH or (seg.kind is Kind.TRANSFER and base not in seg.attached[seg.arm]))
            and (last is None or not same_run or last.fetch)
        )
        carry = (
            seg.step >= 2
            and seg.kind is Kind.TRANSFER
            and base in seg.attached[seg.arm]
            and (last is None or not same_run or last.carry)
        )
        if last is not None and same_run and (last.fetch, last.carry) == (fetch, carry):
            blocks[-1] = replace(last, segments=(*last.segments, (k, seg)))
        else:
            blocks.append(_Block(seg.arm, ((k, seg),), fetch, carry))
    return blocks


def _timeline(placed: list[tuple[_Block, float]], arm: str) -> list[tuple[int, Segment]]:
    return [s for b, start in placed if b.arm == arm for s in b.at(start)]


def _last_release(timeline: list[tuple[int, Segment]]) -> float:
    """When the arm last let a part go (0 if never)."""
    return max((float(s.times[0]) for _, s in timeline if s.kind is Kind.RELEASE), default=0.0)


def _last_retreat(timeline: list[tuple[int, Segment]]) -> float:
    """When the arm last finished backing off a released part (0 if never)."""
    return max((float(s.times[-1]) for _, s in timeline if s.kind is Kind.RETREAT), default=0.0)


def _pick_ups(plan: Plan, timeline: list[tuple[int, Segment]]) -> list[tuple[float, str, Array]]:
    """Each part the arm takes off the table: when, which, and its world pose there."""
    out = []
    for (_, grasp), (_, after) in itertools.pairwise(timeline):
        if grasp.kind is not Kind.GRASP:
            continue
        arm = grasp.arm
        T_tcp = plan.robot.tcp(grasp.q[-1:], arm)[0]
        for name in set(after.attached[arm]) - set(grasp.attached[arm]):
            out.append((float(grasp.times[-1]), name, T_tcp @ after.attached[arm][name]))
    return out


@functools.cache
def _arm_links(robot: Robot, arm: str) -> tuple[int, ...]:
    """The links an arm's joints move (its links, hand and fingers)."""
    tree = robot.tree
    driven = set(np.asarray(robot.to_full)[robot.arm_columns[arm]].tolist())
    out: set[int] = set()
    for i in range(len(tree.links)):  # parents come before children
        if int(tree.q_index[i]) in driven or int(tree.parent[i]) in out:
            out.add(i)
    return tuple(sorted(out))


def _state(timeline: list[tuple[int, Segment]], t: Array) -> list[tuple[int, Segment] | None]:
    """Per time, the arm's segment then: the last to start at or before it (None: before its
    first)."""
    starts = np.array([float(s.times[0]) for _, s in timeline])
    k = np.searchsorted(starts, t, side="right") - 1
    return [timeline[i] if i >= 0 else None for i in k]


def _joints(seg: Segment, columns: np.ndarray, t: Array) -> Array:
    """The segment's joints ``columns`` at times ``t`` (held at its ends outside it)."""
    return np.stack([np.interp(t, seg.times, seg.q[:, c]) for c in columns], axis=1)


def _clear(
    block: list[tuple[int, Segment]], other: list[tuple[int, Segment]], checks: _Checks, until: float
) -> bool:
    """Whether the fetch or carry ``block`` (shifted) and the other arm's timeline keep the two arms and
    what they carry apart, at every waypoint of either from the fetch's start to its end or to
    ``until`` (where the plan had it start), whichever is later: the other arm's motions before
    then were planned with this arm where it was before the fetch, not where it now waits."""
    t0, t1 = float(block[0][1].times[0]), max(float(block[-1][1].times[-1]), until)
    times = [s.times for _, s in block] + [s.times[(s.times >= t0) & (s.times <= t1)] for _, s in other]
    t = np.unique(np.concatenate(times))
    plan = checks.plan
    arm, robot = block[0][1].arm, plan.robot
    mine, theirs = _state(block, t), _state(other, t)
    cols_mine, cols_theirs = robot.arm_columns[arm], robot.arm_columns[other_arm(arm)]
    groups: dict[tuple, list[int]] = {}
    for i, (a, b) in enumerate(zip(mine, theirs, strict=True)):
        groups.setdefault((a[0] if a else -1, b[0] if b else -1), []).append(i)
    pick_ups = _pick_ups(plan, other)
    for rows in groups.values():
        a, b = mine[rows[0]], theirs[rows[0]]
        assert a is not None
        q = np.tile(a[1].q[0], (len(rows), 1))
        q[:, cols_mine] = _joints(a[1], cols_mine, t[rows])
        if b is not None:
            q[:, cols_theirs] = _joints(b[1], cols_theirs, t[rows])
        else:
            q[:, cols_theirs] = other[0][1].q[0, cols_theirs] if other else a[1].q[0, cols_theirs]
        hands = {arm: a[1], other_arm(arm): b[1] if b is not None else a[1]}
        if not checks.both.with_scene([], _loads(plan, hands), _openings(hands)).collision_free(q).all():
            return False
        if not _clear_of_pick_ups(checks, a[1], q, t[rows], pick_ups):
            return False
    return True


def _clear_of_pick_ups(checks: _Checks, seg: Segment, q: Array, t: Array, pick_ups) -> bool:
    """Whether the fetching arm (moving along ``seg``) and what it carries miss each part the
    other arm has yet to take off the table (the fetch was planned with it in that hand)."""
    plan, arm = checks.plan, seg.arm
    for when, name, T in pick_ups:
        early = t < when
        if not early.any():
            continue
        world = [Obstacle.part(plan.task.part(name).part, T, name)]
        check = checks.without[other_arm(arm)].with_scene(
            world, _loads(plan, {arm: seg}), _openings({arm: seg})
        )
        if not check.collision_free(q[early]).all():
            return False
    return True


def _loads(plan: Plan, hands: dict[str, Segment]) -> list[Attachment]:
    """What each hand carries in the segment given for it."""
    part = lambda n: plan.task.part(n).part  # noqa: E731
    return [
        Attachment(arm, part(n), T, n) for arm, seg in hands.items() for n, T in seg.attached[arm].items()
    ]


def _openings(hands: dict[str, Segment]) -> dict[str, float]:
    return {arm: seg.opening[arm] for arm, seg in hands.items() if arm in seg.opening}


def _pieces(placed: list[tuple[_Block, float]], robot: Robot) -> list[Segment]:
    """The placed blocks as one sequence of segments: cut wherever either arm's segment starts
    or ends; a still segment (jaws closing or opening) at its instant, between the pieces. A
    piece is named by the segment that began first, but where the sub-assembly's carry runs
    (its step's choice moves the parts a replay judges)."""
    lines = {arm: _timeline(placed, arm) for arm in ARMS}
    fetched = {k for b, _ in placed if b.fetch for k, _ in b.segments}
    carried = {k for b, _ in placed if b.carry for k, _ in b.segments}
    every = sorted(
        (s for line in lines.values() for s in line), key=lambda ks: (float(ks[1].times[0]), ks[0])
    )
    cuts = np.unique(np.concatenate([[s.times[0], s.times[-1]] for _, s in every]))
    out: list[Segment] = []
    for i, t0 in enumerate(cuts):
        for k, seg in every:
            if seg.times[0] == t0 and seg.times[-1] == t0:  # an instant, the other arm moving on
                through = [
                    ks for ks in every if ks[1].arm != seg.arm and ks[1].times[0] < t0 < ks[1].times[-1]
                ]
                out.append(
                    _piece(lines, fetched, (k, seg), next(iter(through), None), np.array([t0, t0]), robot)
                )
        if i + 1 == len(cuts):
            break
        t1 = cuts[i + 1]
        active = [
            (k, s) for k, s in every if s.times[0] <= t0 and s.times[-1] >= t1 and s.times[-1] > s.times[0]
        ]
        if not active:
            continue
        first, also = active[0], (active[1] if len(active) > 1 else None)
        if also is not None and also[0] in carried:  # the sub-assembly's carry names its pieces
            first, also = also, first
        inner = np.unique(np.concatenate([s.times[(s.times > t0) & (s.times < t1)] for _, s in active]))
        ts = _apart(np.concatenate([[t0], inner, [t1]]))
        out.append(_piece(lines, fetched, first, also, ts, robot))
    return out


#: Waypoint times of the two arms closer than this are one [s] (they differ by rounding).
_SAME_TIME = 1e-6


def _apart(t: Array) -> Array:
    """Sorted times without those within :data:`_SAME_TIME` of the one kept before (the last,
    the piece's end, always kept)."""
    keep = [0]
    for i in range(1, len(t) - 1):
        if t[i] - t[keep[-1]] > _SAME_TIME and t[-1] - t[i] > _SAME_TIME:
            keep.append(i)
    return t[[*keep, len(t) - 1]]


def _piece(
    lines: dict[str, list[tuple[int, Segment]]],
    fetched: set[int],
    first: tuple[int, Segment],
    also: tuple[int, Segment] | None,
    t: Array,
    robot: Robot,
) -> Segment:
    """One piece at times ``t``: ``first``'s segment (its name, kind and step) with the other
    arm moving along ``also`` or standing where its own segments left it."""
    k, seg = first
    arm, other = seg.arm, other_arm(seg.arm)
    theirs = also if also is not None else _state(lines[other], t[:1])[0]
    if theirs is None and lines[other]:  # before its first segment: where that one starts
        theirs = lines[other][0]
    q = _joints(seg, np.arange(robot.dof), t)
    if theirs is not None:
        q[:, robot.arm_columns[other]] = _joints(theirs[1], robot.arm_columns[other], t)
    # what the other hand holds and how wide it opens: as its own segment says, or as this one
    # does where this one comes later in the plan and is not a fetch moved earlier (a part
    # released onto the sub-assembly it holds)
    source = first if theirs is None or (k not in fetched and k > theirs[0]) else theirs
    attached = {arm: seg.attached[arm], other: source[1].attached[other]}
    opening = {**seg.opening, **({other: source[1].opening[other]} if other in source[1].opening else {})}
    gravity = seg.gravity if seg.gravity is not None else (also[1].gravity if also is not None else None)
    return replace(
        seg,
        q=q,
        t=t,
        attached=attached,
        opening=opening,
        gravity=gravity,
        also=also[1].kind if also else None,
    )
