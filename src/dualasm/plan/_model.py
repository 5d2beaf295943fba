"""The plan (DESIGN §7): what the robot does, segment by segment, and what each hand carries. The
planner makes a :class:`Plan`; the bundle reader makes one from ``plan.json``; the check, the
physics replay, the viewer and the exporters read one. A new kind of motion is a new
:class:`Kind`: its traits say who moves and which contacts the exact check allows."""

from __future__ import annotations

import hashlib
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from enum import StrEnum
from functools import cached_property
from typing import Literal, NamedTuple

import numpy as np

from ..geometry import Array, invert
from ..gravity import FELT_WINDOW_S, GRAVITY, felt_gravity, table_blocks
from ..robot import ARMS, Robot
from ..task import Task
from ._stats import PlanStats, StepCounts

Status = Literal["solved", "failed"]

#: The joint step the planner promises between waypoints [rad]; a bundle is checked against it,
#: whatever ``max_joint_step`` it states.
MAX_JOINT_STEP = 0.02


class Contact(StrEnum):
    """A contact a segment may make, by the roles of what touches (checked exactly in
    ``dualasm check``; every other contact is a collision)."""

    CARRIED_TABLE = "carried-table"
    """Every carried part with the table (lifted off it or set down on it)."""
    ADDED_SEAT = "added-seat"
    """The step's added part with the sub-assembly it is seated on (in a regrasp, step 0, the
    part set down with the table)."""
    ADDED_HAND = "added-hand"
    """The step's added part with the fingers of the hand that let it go."""


class Kind(StrEnum):
    """The kinds of segment. Each is one arm moving (its name's middle word), with the contacts
    it may make and whether it ends with the added part on its seat."""

    contacts: frozenset[Contact]
    seats: bool

    def __new__(cls, value: str, contacts: tuple[Contact, ...] = (), seats: bool = False) -> Kind:
        kind = str.__new__(cls, value)
        kind._value_ = value
        kind.contacts = frozenset(contacts)
        kind.seats = seats
        return kind

    TRANSIT = "transit"
    """An empty hand moves (or a hand moves home)."""
    APPROACH = "approach"
    """Straight in to a grasp, jaws open."""
    GRASP = "grasp"
    """The jaws close (the arm stands still)."""
    LIFT = "lift", (Contact.CARRIED_TABLE,)
    """Straight up off the table with the part."""
    TRANSFER = "transfer"
    """Carrying: a part to the assembly pose, or the sub-assembly under the gravity constraint."""
    INSERT = "insert", (Contact.ADDED_SEAT,), True
    """Straight along the removal direction onto the sub-assembly."""
    RELEASE = "release", (Contact.ADDED_SEAT, Contact.ADDED_HAND)
    """The jaws open (the arm stands still), the part on its seat or on the table."""
    RETREAT = "retreat", (Contact.ADDED_HAND,)
    """Straight back off the released part."""
    REGRASP = "regrasp", (Contact.CARRIED_TABLE,)
    """Straight down to set a part on the table in another stable placement."""


@dataclass(frozen=True, eq=False)
class Gravity:
    """The gravity constraint in force through a segment: one row per free direction of a loose
    part."""

    frame_part: str
    """The part whose frame the directions are in (the base)."""
    removal: Array = field(repr=False)
    """``(k, 3)`` free directions, assembly frame."""
    threshold_deg: Array = field(repr=False)
    """``(k,)`` each row's threshold [deg]."""
    parts: tuple[str, ...] = ()
    """Each row's part (empty in bundles that predate it: the rows follow the steps)."""


@dataclass(frozen=True, eq=False)
class Segment:
    """One motion of one arm, or a still moment in which a hand opens or closes."""

    name: str
    """``step{k}/{arm}/{kind}`` (``regrasp/{arm}/{kind}`` before the steps)."""
    step: int
    """The assembly step (0: a regrasp before the steps)."""
    kind: Kind
    arm: str
    """The arm that moves."""
    q: Array = field(repr=False)
    """``(m, dof)`` waypoints, planned joint vectors (the order of ``Robot.joint_names``)."""
    attached: Mapping[str, Mapping[str, Array]] = field(repr=False)
    """Per arm: part name -> ``T_tcp_part`` ``(4, 4)``, through the segment."""
    opening: Mapping[str, float] = field(default_factory=dict)
    """Per arm, the jaw opening [m] (absent: the robot config's stroke)."""
    gravity: Gravity | None = None
    t: Array | None = field(default=None, repr=False)
    """``(m,)`` seconds from the start of the plan (``None`` until the path is timed)."""
    also: Kind | None = None
    """While ``arm`` moves, the other arm moves too, in a segment of this kind (``None``: it
    stands still). Its joints are in ``q`` like every joint."""

    def timed(self, t: Array, q: Array) -> Segment:
        """The segment with times ``t`` ``(m,)`` at waypoints ``q`` ``(m, dof)``."""
        return replace(self, t=t, q=q)

    @property
    def times(self) -> Array:
        """``(m,)`` [s]; the segment must have been timed."""
        assert self.t is not None, f"{self.name}: not timed"
        return self.t


@dataclass(frozen=True, eq=False)
class PlanStep:
    """How one assembly step is done."""

    index: int
    added: str
    held: tuple[str, ...]
    """The parts already in the sub-assembly."""
    holding_arm: str
    T_world_asm: Array = field(repr=False)
    """``(4, 4)`` the assembly pose: the assembly frame in the world as the part is inserted."""
    removal: Array = field(repr=False)
    """``(k, 3)`` the added part's removal directions, assembly frame."""
    threshold_deg: float
    pose: int | None = None
    """Index into the assembly space (``None``: not known, as in older bundles)."""
    hold_grasp: int | None = None
    """Index of the holding grasp (the grasp set followed by its flipped copy)."""
    add_grasp: int | None = None
    counts: StepCounts = field(default_factory=StepCounts)
    on_table: bool = False
    """The sub-assembly rests on the table through the step (the table holds it, where the base
    rests); ``holding_arm`` is then the arm that does not insert, and stays still."""
    put_down: bool = False
    """After the step the holding hand sets the sub-assembly down where it took the base from,
    and a hand takes it up again (the next step's holding arm and grasp)."""

    @property
    def assembling_arm(self) -> str:
        return "right" if self.holding_arm == "left" else "left"


class PlanPart(NamedTuple):
    """A part as the plan states it (checked against the task)."""

    mass: float
    """[kg]"""
    com: Array
    """``(3,)`` centre of mass, part frame [m]."""
    T_world_start: Array
    T_asm_part: Array


class LooseParts(NamedTuple):
    """A part seated on a carried sub-assembly, at each waypoint of a segment."""

    part: str
    angle_deg: Array
    """``(m,)`` its free direction nearest gravity, to gravity [deg]."""
    threshold_deg: float
    removal_world: Array
    """``(m, 3)`` that direction in the world."""


#: Per part a hand carries through a segment: the hand and the part's world poses ``(m, 4, 4)``.
Carried = dict[str, tuple[str, Array]]


@dataclass(frozen=True, eq=False)
class Plan:
    """A plan, solved or not (``status``, ``reason``)."""

    task: Task = field(repr=False)
    robot: Robot = field(repr=False)
    seed: int
    status: Status
    reason: str
    steps: tuple[PlanStep, ...] = field(repr=False)
    """The solved steps, in order."""
    segments: tuple[Segment, ...] = field(repr=False)
    """Timed, in order (empty when the plan failed)."""
    parts: Mapping[str, PlanPart] = field(repr=False)
    table_height: float
    """[m], world z of the table top."""
    max_joint_step: float = MAX_JOINT_STEP
    """The largest joint change between waypoints the plan states [rad]."""
    stats: PlanStats = field(default_factory=PlanStats, repr=False)

    @property
    def solved(self) -> bool:
        return self.status == "solved"

    @property
    def duration(self) -> float:
        """[s] of motion (0 without segments)."""
        return float(self.segments[-1].times[-1]) if self.segments else 0.0

    def step(self, index: int) -> PlanStep | None:
        return next((s for s in self.steps if s.index == index), None)

    def digest(self) -> str:
        """A short hash of what the plan does (status, reason, every step's choice, every
        segment's waypoints and times): equal digests, the same plan."""
        h = hashlib.sha256(f"{self.status}|{self.reason}".encode())
        for s in self.steps:
            picked = () if s.pose is None else (s.pose, s.hold_grasp, s.add_grasp)
            table = f"|table{s.add_grasp}" if s.on_table else ""
            h.update(f"{s.index}|{s.holding_arm}|solved|{picked}{table}".encode())
        for seg in self.segments:
            h.update(seg.name.encode() + (f"+{seg.also}".encode() if seg.also else b""))
            h.update(np.ascontiguousarray(seg.q).tobytes())
            h.update(np.ascontiguousarray(seg.times).tobytes())
        return h.hexdigest()[:12]

    @property
    def motion_s(self) -> float:
        """The arms' motion time added up [s]: a segment in which both move counts twice. With
        one arm moving at a time, :attr:`duration` (the makespan)."""
        return float(sum((s.times[-1] - s.times[0]) * (2 if s.also else 1) for s in self.segments))

    def carried(self, seg: Segment) -> Carried:
        """Per part a hand carries through ``seg``: that hand, and the part's world poses
        ``(m, 4, 4)`` at the segment's waypoints, by forward kinematics."""
        robot = self.robot
        Ts = robot.fk_numpy(seg.q, seg.opening)
        out = {}
        for side in ARMS:
            T_tcp = Ts[:, robot.flange_index[side]] @ robot.arm(side).T_flange_tcp
            for name, T in seg.attached[side].items():
                out[name] = (side, T_tcp @ T)
        return out

    def loose(self, carried: Carried, times: Array | None = None) -> list[LooseParts]:
        """Where gravity matters in a segment whose carried parts are ``carried`` (see
        :meth:`carried`): while a hand carries the base, the loose parts seated on it in that
        hand (``Task.seated``: every placed part, or with cones those with a free direction),
        each with the angles [deg] ``(m,)`` to gravity of its free direction nearest gravity at
        the segment's waypoints, its threshold, and that direction in the world ``(m, 3)``.
        With the waypoints' ``times (m,)`` [s], gravity is the one the part feels as the hand
        moves it: g minus its centre of mass's acceleration."""
        base = self.task.base.name
        holder = carried.get(base, (None,))[0]
        if holder is None:
            return []
        R = carried[base][1][:, :3, :3]
        placed = sum(carried.get(s.part, (None,))[0] == holder for s in self.task.steps)
        out = []
        for s in self.task.seated(placed):
            world = np.einsum("mij,kj->mki", R, s.directions)  # (m, k, 3)
            if times is None:
                down = np.broadcast_to(GRAVITY, (len(R), 3))
            else:
                T = carried[s.part][1]
                com = T[:, :3, :3] @ self.task.part(s.part).part.com + T[:, :3, 3]
                down = felt_gravity(com, times)
            angles = np.degrees(np.arccos(np.clip(np.einsum("mki,mi->mk", world, down), -1.0, 1.0)))
            worst = np.argmin(angles, axis=1)
            rows = np.arange(len(R))
            out.append(LooseParts(s.part, angles[rows, worst], s.threshold_deg, world[rows, worst]))
        return out

    def felt_loose(self, index: int) -> list[LooseParts]:
        """:meth:`loose` of segment ``index`` under the gravity its loose parts feel, their
        acceleration taken over the plan's waypoints up to :data:`FELT_WINDOW_S` before and
        after it too (at rest before the plan's first waypoint and after its last)."""
        seg = self.segments[index]
        before = self._around(index, -1, float(seg.times[0]) - FELT_WINDOW_S)
        after = self._around(index, 1, float(seg.times[-1]) + FELT_WINDOW_S)
        t = np.concatenate([before[0], seg.times, after[0]])
        wide = replace(seg, q=np.vstack([before[1], seg.q, after[1]]), t=t)
        inner = slice(len(before[0]), len(t) - len(after[0]))
        return [
            LooseParts(p.part, p.angle_deg[inner], p.threshold_deg, p.removal_world[inner])
            for p in self.loose(self.carried(wide), t)
        ]

    def _around(self, index: int, way: int, until: float) -> tuple[Array, Array]:
        """Times ``(k,)`` and waypoints ``(k, dof)`` of the segments before (``way`` -1) or after
        (+1) segment ``index`` back to (on to) time ``until``, in time order, and one more."""
        seg = self.segments[index]
        edge = float(seg.times[0 if way < 0 else -1])
        ts, qs = [], []
        k = index + way
        while 0 <= k < len(self.segments):
            other = self.segments[k]
            near = (other.times < edge) if way < 0 else (other.times > edge)
            ts.append(other.times[near])
            qs.append(other.q[near])
            if np.any(other.times[near] <= until if way < 0 else other.times[near] >= until):
                break
            k += way
        if not ts:
            return np.zeros(0), np.zeros((0, seg.q.shape[1]))
        if way < 0:
            ts, qs = ts[::-1], qs[::-1]
        return np.concatenate(ts), np.vstack(qs)

    def gripped(self, seg: Segment) -> dict[str, dict[str, Array]]:
        """Per arm, the part its closed jaws hold in ``seg`` (part -> ``T_tcp_part``): the base
        for the hand carrying the sub-assembly (the parts seated on it are only listed with
        it), else what the hand carries."""
        base = self.task.base.name
        out = {}
        for arm in ARMS:
            attached = seg.attached[arm]
            out[arm] = {base: attached[base]} if base in attached else dict(attached)
        return out

    def seated(self, seg: Segment) -> list[str]:
        """The parts seated on the sub-assembly in ``seg``: carried with the base, not gripped;
        or, while the sub-assembly rests on the table, released onto it (:meth:`on_table`)."""
        base = self.task.base.name
        for arm in ARMS:
            if base in seg.attached[arm]:
                return [n for n in seg.attached[arm] if n != base]
        index = next((i for i, s in enumerate(self.segments) if s is seg), None)
        return self.on_table[index] if index is not None and self.on_table else []

    @cached_property
    def on_table(self) -> list[list[str]]:
        """Per segment, the parts seated on the sub-assembly as it rests on the table: the
        parts a hand has inserted and let go, while no hand carries the base (the steps the
        table holds, :attr:`PlanStep.on_table`, and a sub-assembly set down between two steps);
        empty for plans in which a hand holds the sub-assembly from the first step on."""
        base, order = self.task.base.name, [s.part for s in self.task.steps]
        inserted: set[str] = set()
        out = []
        for seg in self.segments:
            now = {n for side in ARMS for n in seg.attached[side]}
            out.append([] if base in now else [n for n in order if n in inserted and n not in now])
            if seg.kind is Kind.INSERT:
                inserted |= set(seg.attached[seg.arm])
        return out if any(out) else []

    def resting_loose(self, T_world_base: Array, seated: list[str]) -> list[LooseParts]:
        """The parts ``seated`` on the sub-assembly as it rests on the table, the base at
        ``T_world_base``: each with the angle [deg] ``(1,)`` to gravity of its free direction
        nearest gravity among those the table does not block (:func:`table_blocks`), its
        threshold, and that direction in the world ``(1, 3)``."""
        placed = sum(s.part in seated for s in self.task.steps)
        T_base_asm = invert(self.task.T_asm_part(self.task.base.name))
        out = []
        for s in self.task.seated(placed):
            if s.part not in seated:
                continue
            T_world_part = T_world_base @ T_base_asm @ self.task.T_asm_part(s.part)
            world = (T_world_base[:3, :3] @ T_base_asm[:3, :3] @ s.directions.T).T  # (k, 3)
            mesh = self.task.part(s.part).part.mesh
            free = ~table_blocks(world, mesh.vertices, T_world_part, self.table_height)
            if not free.any():
                continue
            angles = np.degrees(np.arccos(np.clip(world[free] @ GRAVITY, -1.0, 1.0)))
            w = int(np.argmin(angles))
            out.append(LooseParts(s.part, angles[w : w + 1], s.threshold_deg, world[free][w][None]))
        return out

    def allowed_contacts(self, seg: Segment) -> frozenset[frozenset[str]]:
        """The pairs of names (parts, ``table``, ``{arm} hand``) that may touch in ``seg``: what
        its kind's :class:`Contact` roles name (and those of the other arm's, :attr:`Segment.also`)."""
        out: set[frozenset[str]] = set()
        carried = [n for side in ARMS for n in seg.attached[side]]
        step = self.step(seg.step)
        for contact in seg.kind.contacts | (seg.also.contacts if seg.also else frozenset()):
            if contact is Contact.CARRIED_TABLE or (contact is Contact.ADDED_SEAT and seg.step == 0):
                out |= {frozenset((n, "table")) for n in carried}
            elif step is None:
                continue
            elif contact is Contact.ADDED_SEAT:
                seat = step.held if step.on_table else seg.attached[step.holding_arm]
                out |= {frozenset((step.added, n)) for n in seat if n != step.added}
                if step.on_table:  # the table the sub-assembly rests on is part of the seat
                    out.add(frozenset((step.added, "table")))
            elif contact is Contact.ADDED_HAND:
                out.add(frozenset((step.added, f"{step.assembling_arm} hand")))
        return frozenset(out)


def plan_parts(task: Task, table_height: float) -> dict[str, PlanPart]:
    """Every part of ``task`` as a plan states it: mass, centre of mass, settled start pose and
    assembled pose."""
    return {
        p.name: PlanPart(
            float(p.part.mass),
            np.asarray(p.part.com, dtype=float),
            task.T_world_start(p.name, table_height),
            task.T_asm_part(p.name),
        )
        for p in task.parts
    }
