"""Re-checking a plan (in memory or read from a bundle) on its own, with the exact checker:
joint limits, joint-step continuity, collisions (contact allowed only where the segment's kind
allows it: an inserted part with the sub-assembly while it is inserted, a part with the table as
it is lifted, a hand with the part it has just released), the gravity constraint at every
waypoint, no part jumping when it changes hands, and the final relative poses of all parts."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..collision import Attachment, ExactChecker, Obstacle, SphereModel
from ..geometry import Array, invert, rotation_angle
from ..geometry.tolerances import JOINT_ATOL, POSE_POS_TOL, POSE_ROT_TOL, SPEED_RTOL
from ..robot import ARMS
from ._model import MAX_JOINT_STEP, Carried, Plan, Segment

CHECKS = (
    "status",
    "finite",
    "task",
    "limits",
    "continuity",
    "time",
    "hand-over",
    "collision",
    "gravity",
    "final poses",
)


@dataclass(frozen=True)
class Finding:
    check: str
    where: str
    message: str


@dataclass
class CheckReport:
    waypoints: int = 0
    findings: list[Finding] = field(default_factory=list)
    checked: dict[str, int] = field(default_factory=dict)
    """Per check, how many items (waypoints, hand-overs, parts) it looked at."""
    max_findings: int = 20
    """A check stops reporting after this many findings."""

    @property
    def ok(self) -> bool:
        return not self.findings

    def failed(self, check: str) -> list[Finding]:
        return [f for f in self.findings if f.check == check]

    def find(self, check: str, where: str, message: str) -> None:
        if len(self.failed(check)) < self.max_findings:
            self.findings.append(Finding(check, where, message))

    def count(self, check: str, n: int = 1) -> None:
        self.checked[check] = self.checked.get(check, 0) + n


def check_plan(
    plan: Plan,
    *,
    collisions: bool = True,
    max_joint_step: float = MAX_JOINT_STEP,
    progress: Callable[[int], None] | None = None,
    max_findings: int = 20,
) -> CheckReport:
    """Check every waypoint of ``plan`` (as planned, or as read from a bundle), trusting none of
    its numbers: joints move at most ``max_joint_step`` [rad] between waypoints (whatever the
    plan states), every number is finite, masses and thresholds agree with the plan's task.
    ``progress(n)`` is called after each segment with its number of waypoints. A check stops
    reporting after ``max_findings`` findings."""
    report = CheckReport(max_findings=max_findings)
    walk = _Walk(plan, report, max_joint_step, SphereModel.for_robot(plan.robot) if collisions else None)
    walk.plan_level()
    for k, seg in enumerate(plan.segments):
        walk.segment(seg, k)
        if progress is not None:
            progress(len(seg.q))
    walk.final_poses()
    return report


class _Walk:
    """The checks in the order of the plan's segments, with where every part is."""

    def __init__(self, plan: Plan, report: CheckReport, max_joint_step: float, model: SphereModel | None):
        self.plan, self.report, self.max_joint_step, self.model = plan, report, max_joint_step, model
        task = plan.task
        self.world = {p.name: task.T_world_start(p.name, plan.table_height) for p in task.parts}
        self.previous_q: Array | None = None
        self.previous_t = -np.inf

    def plan_level(self) -> None:
        plan, report = self.plan, self.report
        if plan.status != "solved":
            report.find("status", "plan.json", f"the plan failed: {plan.reason or 'no reason given'}")
        for where, message in _not_finite(plan):
            report.find("finite", where, message)
        report.count("finite", len(plan.segments))
        for where, message in _disagreements(plan):
            report.find("task", where, message)
        report.count("task", len(plan.parts) + len(plan.steps))
        for name, entry in plan.parts.items():
            if _pose_error(entry.T_world_start, self.world[name]) is not None:
                report.find("hand-over", f"parts.{name}", "T_world_start differs from task.toml's start pose")

    def segment(self, seg: Segment, index: int) -> None:
        self.report.waypoints += len(seg.q)
        self._limits(seg)
        self._continuity(seg)
        self._time(seg)
        carried = self.plan.carried(seg)  # carried parts by forward kinematics, the others where left
        self._hand_over(seg, carried)
        self._gravity(seg, index)
        if self.model is not None:
            self._collisions(seg, self.model)
        for name, (_, T_world) in carried.items():
            self.world[name] = T_world[-1]
        self.previous_q, self.previous_t = seg.q[-1], float(seg.times[-1])

    def final_poses(self) -> None:
        """The product at the end, relative to the base."""
        plan, world = self.plan, self.world
        base = plan.task.base.name
        for p in plan.task.parts[1:]:
            self.report.count("final poses")
            err = _pose_error(invert(world[base]) @ world[p.name], plan.task.T_asm_part(p.name))
            if err is not None and plan.status == "solved":
                self.report.find("final poses", p.name, f"off its assembled pose by {err}")

    def _limits(self, seg: Segment) -> None:
        robot, q = self.plan.robot, seg.q
        self.report.count("limits", len(q))
        bad = np.flatnonzero(np.any((q < robot.lower - JOINT_ATOL) | (q > robot.upper + JOINT_ATOL), axis=1))
        if len(bad):
            i = int(bad[0])
            j = int(np.argmax(np.maximum(robot.lower - q[i], q[i] - robot.upper)))
            self.report.find(
                "limits", f"{seg.name}[{i}]", f"{robot.joint_names[j]} = {q[i, j]:.4f} rad outside its limits"
            )

    def _continuity(self, seg: Segment) -> None:
        q, previous = seg.q, self.previous_q
        chain = q if previous is None else np.vstack([previous[None], q])
        steps = np.abs(np.diff(chain, axis=0)).max(axis=1) if len(chain) > 1 else np.zeros(0)
        self.report.count("continuity", len(steps))
        bad = np.flatnonzero(~(steps <= self.max_joint_step + JOINT_ATOL))  # NaN fails too
        if len(bad):
            i = int(bad[0]) - (previous is not None)
            self.report.find(
                "continuity",
                f"{seg.name}[{i}]" if i >= 0 else f"{seg.name} start",
                f"joints move {steps[bad[0]]:.4f} rad in one step (at most {self.max_joint_step} allowed)",
            )

    def _time(self, seg: Segment) -> None:
        times = np.concatenate([[self.previous_t], seg.times])
        self.report.count("time", len(seg.times))
        if not np.all(np.diff(times) >= 0):  # NaN fails too
            self.report.find("time", seg.name, "t decreases (or is not a number)")
            return
        chain = seg.q if self.previous_q is None else np.vstack([self.previous_q[None], seg.q])
        dt, step = np.diff(times[-len(chain) :]), np.abs(np.diff(chain, axis=0))
        speed = step / np.where(dt > 0, dt, 1.0)[:, None]
        limit = self.plan.robot.velocity * (1.0 + SPEED_RTOL)
        bad = np.flatnonzero(np.any(np.where(dt[:, None] > 0, speed > limit, step > JOINT_ATOL), axis=1))
        if len(bad):
            i = int(bad[0]) - (self.previous_q is not None)
            j = int(np.argmax(step[bad[0]]))
            self.report.find(
                "time",
                f"{seg.name}[{i}]" if i >= 0 else f"{seg.name} start",
                f"{self.plan.robot.joint_names[j]} moves {step[bad[0], j]:.4f} rad in {dt[bad[0]]:.4f} s "
                f"(its velocity limit {self.plan.robot.velocity[j]:.3f} rad/s)",
            )

    def _hand_over(self, seg: Segment, carried: Carried) -> None:
        for name, (side, T_world) in carried.items():
            self.report.count("hand-over")
            err = _pose_error(T_world[0], self.world[name])
            if err is not None:
                self.report.find(
                    "hand-over",
                    f"{seg.name}[0]",
                    f"{name} jumps by {err} as the segment starts ({side} hand)",
                )

    def _gravity(self, seg: Segment, index: int) -> None:
        """Every part seated on the base while the base is carried, under the gravity it feels
        (g minus its acceleration as the hand moves it); while the sub-assembly rests on the
        table, every part seated on it, by the free directions the table does not block."""
        plan = self.plan
        resting = plan.on_table[index] if plan.on_table else []
        on_table = plan.resting_loose(self.world[plan.task.base.name], resting) if resting else []
        for loose in [*plan.felt_loose(index), *on_table]:
            self.report.count("gravity", len(seg.q))
            bad = np.flatnonzero(~(loose.angle_deg > loose.threshold_deg))
            if len(bad):
                i = int(bad[0]) if len(loose.angle_deg) == len(seg.q) else 0
                self.report.find(
                    "gravity",
                    f"{seg.name}[{i}]",
                    f"{loose.part}: removal at {loose.angle_deg[i]:.1f} deg from the gravity it "
                    f"feels, threshold {loose.threshold_deg:.1f}",
                )

    def _collisions(self, seg: Segment, model: SphereModel) -> None:
        plan, robot, task = self.plan, self.plan.robot, self.plan.task
        carried = {n for side in ARMS for n in seg.attached[side]}
        obstacles = [Obstacle.table(robot.config.table)] + [
            Obstacle.part(task.part(n).part, T, n) for n, T in self.world.items() if n not in carried
        ]
        loads = [
            Attachment(side, task.part(n).part, T, n) for side in ARMS for n, T in seg.attached[side].items()
        ]
        exact = ExactChecker(robot, model, obstacles, loads, surfaces=True)
        allow = plan.allowed_contacts(seg)
        self.report.count("collision", len(seg.q))
        for i, T in enumerate(robot.fk_numpy(seg.q, seg.opening)):
            hit = exact.first_contact(T, allow)
            if hit is not None:
                self.report.find("collision", f"{seg.name}[{i}]", f"{hit[0]} touches {hit[1]}")
                return


def _not_finite(plan: Plan) -> list[tuple[str, str]]:
    """Every segment's times, joints and carried-part poses, and every part's poses and mass,
    must be finite numbers."""
    out = []
    for seg in plan.segments:
        arrays = {"t": seg.times, "q": seg.q} | {
            f"attached.{side}.{n}": T for side, parts in seg.attached.items() for n, T in parts.items()
        }
        out += [
            (seg.name, f"{key} holds a number that is not finite")
            for key, a in arrays.items()
            if not np.isfinite(a).all()
        ]
    for name, entry in plan.parts.items():
        for key, value in entry._asdict().items():
            if not np.isfinite(np.asarray(value, dtype=float)).all():
                out.append((f"parts.{name}.{key}", "not a finite number"))
    return out


def _disagreements(plan: Plan) -> list[tuple[str, str]]:
    """Masses and gravity thresholds the plan states that differ from its task's."""
    task, out = plan.task, []
    for name, entry in plan.parts.items():
        mass = task.part(name).part.mass
        if not np.isclose(entry.mass, mass, rtol=1e-9):
            out.append((f"parts.{name}.mass", f"{entry.mass} kg, task.toml says {mass} kg"))
    thresholds = {s.part: s.threshold_deg for s in task.steps}
    for s in plan.steps:
        if s.added in thresholds and not np.isclose(s.threshold_deg, thresholds[s.added]):
            out.append(
                (
                    f"steps[{s.index}].threshold_deg",
                    f"{s.threshold_deg}, task.toml says {thresholds[s.added]}",
                )
            )
    ordered = [s.threshold_deg for s in task.steps]
    for seg in plan.segments:
        if seg.gravity is None:
            continue
        stated = seg.gravity.threshold_deg
        if seg.gravity.parts:  # a row per free direction, each naming its part
            expected = [thresholds.get(p, np.nan) for p in seg.gravity.parts]
        else:
            expected = ordered[: len(stated)]
        if len(stated) != len(expected) or not np.allclose(stated, expected):
            out.append(
                (f"{seg.name}.gravity", f"thresholds {stated.tolist()} deg, task.toml says {expected}")
            )
    return out


def _pose_error(Ta: Array, Tb: Array) -> str | None:
    """``None`` when the poses agree within the tolerances, else how far apart they are."""
    dp = float(np.linalg.norm(Ta[:3, 3] - Tb[:3, 3]))
    da = float(rotation_angle(Ta[:3, :3], Tb[:3, :3]))
    if dp <= POSE_POS_TOL and da <= POSE_ROT_TOL:
        return None
    return f"{dp * 1e3:.3f} mm, {np.degrees(da):.3f} deg"
