"""Replay a plan bundle in physics: the hands' handles follow the plan's tool-centre points,
interpolated at every physics step (never jumping from waypoint to waypoint); a closed hand
welds the part it grips; every other part is a free body under gravity and friction. Each part
placed on the sub-assembly is tracked against its seat, relative to the base it rests on."""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field

import numpy as np

from ..geometry import Array, matrix_to_wxyz
from ..plan import Plan
from ..precedence import piece_overlaps
from ..robot import ARMS
from ..task import Task
from ._model import build_world, physics_pieces
from ._settings import ASAP_DISPLACEMENT_M, CLEAR_SHARE, ReplayConfig

#: The seats are measured every this many physics steps.
MEASURE_EVERY = 5


@dataclass(frozen=True)
class Departure:
    """Where a part first left its tolerance."""

    t: float
    """[s] from the start of the plan."""
    segment: str
    step: int
    """The segment's step (whose choice of pose and grasps moved the sub-assembly)."""
    waypoint: int
    """Index of the last waypoint of ``segment`` at or before ``t``."""
    drift_mm: float
    angle_deg: float


@dataclass
class Seat:
    """How one placed part kept its seat through the replay."""

    part: str
    step: int
    status: str = "seated"
    """``seated``, ``left`` (out of tolerance at some time) or ``unverifiable`` (see :data:`OVERLAP_M`)."""
    worst_mm: float = 0.0
    """Largest drift of its centre of mass from its seat, relative to the base [mm]."""
    worst_deg: float = 0.0
    """Largest tilt of its removal axis from the seat's, relative to the base [deg]."""
    final_mm: float = float("nan")
    """Drift after the settling time [mm] (ASAP's displacement)."""
    final_deg: float = float("nan")
    overlap_mm: float = 0.0
    """Deepest reach of its or a mate's convex pieces into the other at the assembled pose [mm]."""
    left: Departure | None = None

    @property
    def asap_stable(self) -> bool:
        """Whether ASAP's rule calls it stable: displaced at most :data:`ASAP_DISPLACEMENT_M`."""
        return bool(self.final_mm <= ASAP_DISPLACEMENT_M * 1e3)


@dataclass
class VerifyReport:
    task: str
    seed: int
    seats: list[Seat]
    settings: dict
    simulated_s: float = 0.0
    wall_s: float = 0.0
    first_failure: Seat | None = field(default=None, repr=False)

    @property
    def passed(self) -> bool:
        return not any(s.status == "left" for s in self.seats)

    @property
    def verdict(self) -> str:
        if not self.passed:
            return "failed"
        return "unverifiable" if any(s.status == "unverifiable" for s in self.seats) else "passed"

    def clear(self, share: float) -> bool:
        """Whether every judged seat kept within ``share`` of the tolerances all through, and its
        drift after settling was at least ``share / 2`` of ASAP's displacement away from it: a
        verdict that a finer physics step would not turn."""
        tol_mm, tol_deg = self.settings["tolerance_mm"], self.settings["tolerance_deg"]
        asap_mm = ASAP_DISPLACEMENT_M * 1e3
        return all(
            s.status == "seated"
            and s.worst_mm <= share * tol_mm
            and s.worst_deg <= share * tol_deg
            and abs(s.final_mm - asap_mm) >= share * asap_mm / 2
            for s in self.seats
            if s.status != "unverifiable"
        )

    def summary(self) -> str:
        """One line: the verdict, the seats kept of those judged, the time simulated and how fast."""
        kept = sum(s.status == "seated" for s in self.seats)
        unseen = sum(s.status == "unverifiable" for s in self.seats)
        rate = self.simulated_s / self.wall_s if self.wall_s > 0 else float("inf")
        more = f" ({unseen} more unverifiable)" if unseen else ""
        steps = f"{self.settings.get('timestep_s', 0.0) * 1e3:g} ms steps"
        if "first_timestep_s" in self.settings:
            steps += f", after {self.settings['first_timestep_s'] * 1e3:g} ms ones came near a tolerance"
        return (
            f"{self.verdict}: {kept} of {len(self.seats) - unseen} seats kept{more}; "
            f"{self.simulated_s:.1f} s simulated in {self.wall_s:.1f} s ({rate:.1f} x real time, {steps})"
        )

    def to_json(self) -> dict:
        def seat(s: Seat) -> dict:
            d = asdict(s)
            d["asap_stable"] = s.asap_stable
            return {k: (None if isinstance(v, float) and not np.isfinite(v) else v) for k, v in d.items()}

        return {
            "format": "dualasm.verify/1",
            "task": self.task,
            "seed": self.seed,
            "verdict": self.verdict,
            "settings": self.settings,
            "seats": [seat(s) for s in self.seats],
            "asap": {
                "displacement_m": ASAP_DISPLACEMENT_M,
                "stable": sum(s.asap_stable for s in self.seats if s.status != "unverifiable"),
                "of": sum(s.status != "unverifiable" for s in self.seats),
            },
            "simulated_s": self.simulated_s,
            "wall_s": self.wall_s,
        }


def _tcp_track(plan: Plan) -> tuple[Array, dict[str, Array]]:
    """Every waypoint's time ``(n,)`` and, per arm, its tool-centre point ``(n, 4, 4)``."""
    robot = plan.robot
    t = np.concatenate([s.times for s in plan.segments])
    T = {arm: [] for arm in ARMS}
    for s in plan.segments:
        Ts = robot.fk_numpy(s.q, s.opening)
        for arm in ARMS:
            T[arm].append(Ts[:, robot.flange_index[arm]] @ robot.arm(arm).T_flange_tcp)
    return t, {arm: np.concatenate(v) for arm, v in T.items()}


def interpolate_poses(t_way: Array, T_way: Array, t: Array) -> tuple[Array, Array]:
    """Positions ``(m, 3)`` and ``wxyz`` quaternions ``(m, 4)`` at times ``t`` ``(m,)``, linear
    between the waypoints' poses ``T_way`` ``(n, 4, 4)`` at ``t_way`` (quaternions normalised; a
    repeated time takes the later waypoint)."""
    i = np.clip(np.searchsorted(t_way, t, side="right") - 1, 0, len(t_way) - 1)
    j = np.minimum(i + 1, len(t_way) - 1)
    span = t_way[j] - t_way[i]
    a = np.where(span > 0, (t - t_way[i]) / np.where(span > 0, span, 1.0), 0.0)[:, None]
    q = matrix_to_wxyz(T_way[:, :3, :3])
    qi, qj = q[i], q[j]
    qj = np.where(np.einsum("ij,ij->i", qi, qj)[:, None] < 0, -qj, qj)
    quat = (1 - a) * qi + a * qj
    pos = (1 - a) * T_way[i, :3, 3] + a * T_way[j, :3, 3]
    return pos, quat / np.linalg.norm(quat, axis=1, keepdims=True)


def seat_errors(
    T_base: Array, T_parts: Array, T_asm_parts: Array, coms: Array, axes: Array
) -> tuple[Array, Array]:
    """How far parts are from their seats on the base: the drift of each centre of mass [m] and
    the tilt [deg] of each part's removal axis, ``(k,)`` each (a turn about that axis, as of a
    ring about its branch, does not unseat it and is not counted). From world poses ``T_base``
    ``(4, 4)`` and ``T_parts`` ``(k, 4, 4)``, the seats ``T_asm_parts`` ``(k, 4, 4)`` and the removal
    directions ``axes`` ``(k, 3)`` (base frame), and the centres ``coms`` ``(k, 3)`` (part frames)."""
    rel = np.linalg.inv(T_base) @ T_parts
    now = np.einsum("kij,kj->ki", rel[:, :3, :3], coms) + rel[:, :3, 3]
    seat = np.einsum("kij,kj->ki", T_asm_parts[:, :3, :3], coms) + T_asm_parts[:, :3, 3]
    in_part = np.einsum("kji,kj->ki", T_asm_parts[:, :3, :3], axes)  # each axis in its part's frame
    turned = np.einsum("kij,kj->ki", rel[:, :3, :3], in_part)
    cos = np.einsum("ki,ki->k", turned, axes) / np.linalg.norm(axes, axis=1) ** 2
    return np.linalg.norm(now - seat, axis=1), np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))


def seat_overlaps(task: Task) -> dict[tuple[str, str], float]:
    """(placed part, earlier mate) -> the deepest reach [m] of either's convex pieces (as the
    simulation has them, :func:`physics_pieces`) into the other at the assembled pose, for every
    pair of parts that reach into each other at all."""
    names = [p.name for p in task.parts]
    pairs = [(a, b) for i, a in enumerate(names) for b in names[i + 1 :]]
    out: dict[tuple[str, str], float] = {}
    for o in piece_overlaps(task, pairs, physics_pieces(task)):
        if o.depth > 0:
            key = (o.part, o.mate) if names.index(o.part) > names.index(o.mate) else (o.mate, o.part)
            out[key] = max(out.get(key, 0.0), o.depth)
    return out


@dataclass
class Frame:
    """The simulated parts at one time, for a video."""

    t: float
    segment: int
    parts: dict[str, Array]


def replay(
    plan: Plan,
    config: ReplayConfig | None = None,
    *,
    frame_every_s: float | None = None,
    progress: Callable[[float], None] | None = None,
) -> tuple[VerifyReport, list[Frame]]:
    """Replay ``plan`` (solved) in MuJoCo and judge every placed part's seat (``config``: the
    physics and the tolerances; default: :class:`ReplayConfig`'s). Returns the report and, when
    ``frame_every_s`` is given, the parts' simulated poses at that interval. ``progress`` is
    called with the share of the replay done."""
    started = time.perf_counter()
    config = config or ReplayConfig()
    if config.first_timestep > config.physics.timestep:
        quick = dataclasses.replace(
            config, physics=dataclasses.replace(config.physics, timestep=config.first_timestep)
        )
        share = None if progress is None else (lambda done: progress(done / 2))
        report, frames = _replay_once(plan, quick, frame_every_s, share, started)
        if report.clear(CLEAR_SHARE):
            if progress is not None:
                progress(1.0)
            return report, frames
        share = None if progress is None else (lambda done: progress(0.5 + done / 2))
        report, frames = _replay_once(plan, config, frame_every_s, share, started)
        report.settings["first_timestep_s"] = config.first_timestep
        return report, frames
    return _replay_once(plan, config, frame_every_s, progress, started)


def _replay_once(
    plan: Plan,
    config: ReplayConfig,
    frame_every_s: float | None,
    progress: Callable[[float], None] | None,
    started: float,
) -> tuple[VerifyReport, list[Frame]]:
    run = _Replay(plan, config)
    step = None if frame_every_s is None else max(1, round(frame_every_s / run.physics.timestep))
    frames: list[Frame] = []
    last = run.n_steps - 1
    for k in range(run.n_steps):
        run.step(k)
        if step is not None and (k % step == 0 or k == last):
            frames.append(Frame(float(run.data.time), run.current, run.world.part_poses()))
        if progress is not None and k % 2000 == 0:
            progress(k / run.n_steps)
    if progress is not None:
        progress(1.0)
    return run.report(time.perf_counter() - started), frames


class _Replay:
    """One replay: the world, the hands' handles at every physics step, the seats judged."""

    def __init__(self, plan: Plan, config: ReplayConfig) -> None:
        self.plan, self.config, self.physics = plan, config, config.physics
        task = plan.task
        self.base = task.base.name
        self.seats = {s.part: Seat(s.part, s.index) for s in task.steps if s.part != self.base}
        unseen = self._unverifiable(seat_overlaps(task))
        self.world = build_world(
            task,
            plan.robot.config.table,
            friction=self.physics.friction,
            timestep=self.physics.timestep,
            unseen=unseen,
        )
        self.mj, self.model, self.data = self.world.mj, self.world.model, self.world.data
        self.T_asm = {n: task.T_asm_part(n) for n in self.seats}
        self.axes = {s.part: np.asarray(s.removal, dtype=float) for s in task.steps}
        self.coms = {n: np.asarray(task.part(n).part.com, dtype=float) for n in self.seats}
        self._track()
        self.current, self.tracked = -1, []
        h = plan.robot.config.table.height
        # held still until a hand takes them; but a base the table holds from the first step,
        # which rests free
        table_first = bool(plan.steps) and plan.steps[0].on_table
        self.resting = {p.name for p in task.parts} - ({self.base} if table_first else set())
        for name in self.resting:
            self.world.rest(name, task.T_world_start(name, h))

    def _unverifiable(self, overlaps: dict[tuple[str, str], float]) -> list[tuple[str, str]]:
        """Each seat's deepest overlap recorded; the pairs deeper than allowed (their seats not judged)."""
        for (part, _), depth in overlaps.items():
            self.seats[part].overlap_mm = max(self.seats[part].overlap_mm, float(depth) * 1e3)
        unseen = [pair for pair, depth in overlaps.items() if depth > self.config.overlap_mm / 1e3]
        for part, _ in unseen:
            self.seats[part].status = "unverifiable"
        return unseen

    def _track(self) -> None:
        """Every physics step's time, the hands' handle poses then, and the segment under way."""
        timestep, segments = self.physics.timestep, self.plan.segments
        t_way, T_way = _tcp_track(self.plan)
        end = float(t_way[-1])
        self.n_steps = int(np.ceil(end / timestep)) + int(np.ceil(self.config.settle / timestep))
        self.times = np.minimum(np.arange(self.n_steps) * timestep, end)
        self.handles = {arm: interpolate_poses(t_way, T_way[arm], self.times) for arm in ARMS}
        starts = np.array([s.times[0] for s in segments])
        self.seg_of = np.clip(np.searchsorted(starts, self.times, side="right") - 1, 0, len(segments) - 1)

    def step(self, k: int) -> None:
        if self.seg_of[k] != self.current:
            self._enter(int(self.seg_of[k]))
        for arm in ARMS:
            self.world.set_handle(arm, self.handles[arm][0][k], self.handles[arm][1][k])
        self.mj.mj_step(self.model, self.data)
        if self.tracked and (k % MEASURE_EVERY == 0 or k == self.n_steps - 1):
            self._measure(k)

    def _enter(self, index: int) -> None:
        """A new segment: the hands hold what it grips; newly seated parts are tracked (or, where
        their seat cannot be shown, kept there)."""
        self.current = index
        seg, world = self.plan.segments[index], self.world
        hold = self.plan.gripped(seg)
        for arm in ARMS:
            for name in world.body:
                world.hold(arm, name, hold[arm].get(name))
                if name in hold[arm] and name in self.resting:
                    self.resting.discard(name)
                    world.rest(name, None)
        for name in set(self.plan.seated(seg)) - set(self.tracked):
            if name in world.seat_weld:  # its seat cannot be shown: kept there, not judged
                world.fix_to_seat(name, self.T_asm[name])
        self.tracked = self.plan.seated(seg)

    def _measure(self, k: int) -> None:
        tracked = self.tracked
        poses = self.world.part_poses()
        drift, angle = seat_errors(
            poses[self.base],
            np.array([poses[n] for n in tracked]),
            np.array([self.T_asm[n] for n in tracked]),
            np.array([self.coms[n] for n in tracked]),
            np.array([self.axes[n] for n in tracked]),
        )
        for n, d, a in zip(tracked, drift, angle, strict=True):
            s = self.seats[n]
            s.worst_mm, s.worst_deg = max(s.worst_mm, float(d) * 1e3), max(s.worst_deg, float(a))
            if s.left is None and (d > self.physics.tolerance_mm / 1e3 or a > self.physics.tolerance_deg):
                s.left = self._departure(k, float(d), float(a))
                if s.status == "seated":
                    s.status = "left"
            if k == self.n_steps - 1:
                s.final_mm, s.final_deg = float(d) * 1e3, float(a)

    def _departure(self, k: int, drift_m: float, angle_deg: float) -> Departure:
        seg = self.plan.segments[self.current]
        w = int(np.clip(np.searchsorted(seg.times, self.times[k], side="right") - 1, 0, len(seg.times) - 1))
        return Departure(float(self.data.time), seg.name, seg.step, w, drift_m * 1e3, angle_deg)

    def report(self, wall_s: float) -> VerifyReport:
        p, c = self.physics, self.config
        failures = [s for s in self.seats.values() if s.status == "left" and s.left is not None]
        return VerifyReport(
            task=self.plan.task.name,
            seed=self.plan.seed,
            seats=list(self.seats.values()),
            settings={
                "friction": p.friction,
                "tolerance_mm": p.tolerance_mm,
                "tolerance_deg": p.tolerance_deg,
                "settle_s": c.settle,
                "timestep_s": p.timestep,
                "overlap_mm": c.overlap_mm,
            },
            simulated_s=float(self.data.time),
            wall_s=wall_s,
            first_failure=min(failures, key=lambda s: s.left.t if s.left else 0.0) if failures else None,
        )


def describe(seat: Seat) -> str:
    """One line on how a part left its seat."""
    d = seat.left
    assert d is not None
    return (
        f"{seat.part} left its seat at t = {d.t:.2f} s in {d.segment} (waypoint {d.waypoint}): "
        f"{d.drift_mm:.1f} mm, {d.angle_deg:.1f} deg; worst {seat.worst_mm:.0f} mm, {seat.worst_deg:.0f} deg"
    )


class PhysicsJudge:
    """A judge for the planner (``plan_task(judge=...)``): the plan replayed (:func:`replay` with
    ``config``); a part leaving its seat rejects the choice of the step it left in. ``last``:
    the report on the last plan judged."""

    def __init__(self, config: ReplayConfig | None = None) -> None:
        self.config = config or ReplayConfig()
        self.last: VerifyReport | None = None

    def __call__(self, plan: Plan) -> tuple[int, str] | None:
        self.last, _ = replay(plan, self.config)
        seat = self.last.first_failure
        if seat is None or seat.left is None:
            return None
        hint = "is its threshold too low for friction? `dualasm probe` derives one"
        return max(seat.left.step, 1), f"physics: {describe(seat)} ({hint})"
