"""Re-checking a plan bundle on its own, with the exact checker: joint limits, joint-step
continuity, collisions (contact allowed only where the plan makes it: an inserted part with the
sub-assembly while it is inserted, a part with the table as it is lifted, a hand with the part
it has just released), the gravity constraint at every waypoint, no part jumping when it
changes hands, and the final relative poses of all parts."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..collision import Attachment, ExactChecker, Obstacle, SphereModel
from ..geometry import Array, invert, rotation_angle
from ..geometry.tolerances import JOINT_ATOL, POSE_POS_TOL, POSE_ROT_TOL
from ..planner import PlanConfig
from ..robot import ARMS
from ._bundle import Bundle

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
#: The joint step the planner promises between waypoints [rad]; a bundle is judged by it, not by
#: the ``max_joint_step`` it states.
MAX_JOINT_STEP = PlanConfig().max_joint_step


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

    @property
    def ok(self) -> bool:
        return not self.findings

    def failed(self, check: str) -> list[Finding]:
        return [f for f in self.findings if f.check == check]


def check_bundle(
    bundle: Bundle,
    *,
    collisions: bool = True,
    max_joint_step: float = MAX_JOINT_STEP,
    progress: Callable[[int], None] | None = None,
    max_findings: int = 20,
) -> CheckReport:
    """Check every waypoint of ``bundle``, trusting none of its numbers: joints move at most
    ``max_joint_step`` [rad] between waypoints (whatever the bundle states), every number is
    finite, masses and thresholds agree with the bundle's task. ``progress(n)`` is called after
    each segment with its number of waypoints. A check stops reporting after ``max_findings``
    findings."""
    report = CheckReport()
    robot, task = bundle.robot, bundle.task

    def find(check: str, where: str, message: str) -> None:
        if len(report.failed(check)) < max_findings:
            report.findings.append(Finding(check, where, message))

    def count(check: str, n: int = 1) -> None:
        report.checked[check] = report.checked.get(check, 0) + n

    if bundle.status != "solved":
        find("status", "plan.json", f"the plan failed: {bundle.data.get('reason', 'no reason given')}")
    for where, message in _not_finite(bundle):
        find("finite", where, message)
    count("finite", len(bundle.segments))
    for where, message in _disagreements(bundle):
        find("task", where, message)
    count("task", len(bundle.data["parts"]) + len(bundle.data["steps"]))
    h = float(bundle.data["table_height"])
    world = {p.name: task.T_world_start(p.name, h) for p in task.parts}
    for name, entry in bundle.data["parts"].items():
        if _pose_error(np.asarray(entry["T_world_start"]), world[name]) is not None:
            find("hand-over", f"parts.{name}", "T_world_start differs from task.toml's start pose")
    steps = {s["index"]: s for s in bundle.data["steps"]}
    model = SphereModel.for_robot(robot) if collisions else None
    base = task.base.name
    previous_q, previous_t = None, -np.inf
    for seg in bundle.segments:
        where = seg.name
        q, t = seg.q, seg.t
        report.waypoints += len(q)
        # limits, continuity, time
        count("limits", len(q))
        bad = np.flatnonzero(np.any((q < robot.lower - JOINT_ATOL) | (q > robot.upper + JOINT_ATOL), axis=1))
        if len(bad):
            i = int(bad[0])
            j = int(np.argmax(np.maximum(robot.lower - q[i], q[i] - robot.upper)))
            find("limits", f"{where}[{i}]", f"{robot.joint_names[j]} = {q[i, j]:.4f} rad outside its limits")
        chain = q if previous_q is None else np.vstack([previous_q[None], q])
        steps_q = np.abs(np.diff(chain, axis=0)).max(axis=1) if len(chain) > 1 else np.zeros(0)
        count("continuity", len(steps_q))
        bad = np.flatnonzero(~(steps_q <= max_joint_step + JOINT_ATOL))  # NaN fails too
        if len(bad):
            i = int(bad[0]) - (previous_q is not None)
            find(
                "continuity",
                f"{where}[{i}]" if i >= 0 else f"{where} start",
                f"joints move {steps_q[bad[0]]:.4f} rad in one step (at most {max_joint_step} allowed)",
            )
        times = np.concatenate([[previous_t], t])
        count("time", len(t))
        if not np.all(np.diff(times) >= 0):  # NaN fails too
            find("time", where, "t decreases (or is not a number)")
        # where every part is: carried parts by forward kinematics, the others where they were left
        carried = bundle.carried(seg)
        for name, (side, T_world) in carried.items():
            count("hand-over")
            err = _pose_error(T_world[0], world[name])
            if err is not None:
                find("hand-over", f"{where}[0]", f"{name} jumps by {err} as the segment starts ({side} hand)")
        # gravity: every part seated on the base while the base is carried
        for loose in bundle.loose(carried):
            count("gravity", len(q))
            bad = np.flatnonzero(~(loose.angle_deg > loose.threshold_deg))
            if len(bad):
                i = int(bad[0])
                find(
                    "gravity",
                    f"{where}[{i}]",
                    f"{loose.part}: removal at {loose.angle_deg[i]:.1f} deg from gravity, "
                    f"threshold {loose.threshold_deg:.1f}",
                )
        if collisions:
            _check_collisions(bundle, seg, model, world, steps, find, count)
        if progress is not None:
            progress(len(q))
        for name, (_, T_world) in carried.items():
            world[name] = T_world[-1]
        previous_q, previous_t = q[-1], t[-1]
    # the product at the end, relative to the base
    for p in task.parts[1:]:
        count("final poses")
        err = _pose_error(invert(world[base]) @ world[p.name], task.T_asm_part(p.name))
        if err is not None and bundle.status == "solved":
            find("final poses", p.name, f"off its assembled pose by {err}")
    return report


def _check_collisions(bundle, seg, model, world, steps, find, count) -> None:
    robot, task = bundle.robot, bundle.task
    carried = {n for side in ARMS for n in seg.attached[side]}
    obstacles = [Obstacle.table(robot.config.table)] + [
        Obstacle.part(task.part(n).part, T, n) for n, T in world.items() if n not in carried
    ]
    loads = [
        Attachment(side, task.part(n).part, T, n) for side in ARMS for n, T in seg.attached[side].items()
    ]
    exact = ExactChecker(robot, model, obstacles, loads, surfaces=True)
    allow = _allowed(seg, steps, task)
    Ts = robot.fk(seg.q, seg.opening)
    count("collision", len(seg.q))
    for i, T in enumerate(Ts):
        hit = exact.first_contact(T, allow)
        if hit is not None:
            find("collision", f"{seg.name}[{i}]", f"{hit[0]} touches {hit[1]}")
            return


def _allowed(seg, steps: dict, task) -> frozenset[frozenset[str]]:
    """The contacts a segment may make: while a part is inserted and released, with every part
    of the sub-assembly; while a part is lifted off or set down on the table (``regrasp``), with the
    table; as a hand lets go and backs off, its fingers with the part it released."""
    if seg.kind in ("lift", "regrasp") or (seg.kind == "release" and seg.step == 0):
        return frozenset(frozenset((n, "table")) for side in ARMS for n in seg.attached[side])
    step = steps.get(seg.step)
    if step is None:
        return frozenset()
    added, adder, holder = step["added"], step["assembling_arm"], step["holding_arm"]
    seated = frozenset(frozenset((added, n)) for n in seg.attached[holder] if n != added)
    if seg.kind == "insert":
        return seated
    if seg.kind == "release":  # still in the hand, already on its seat
        return seated | {frozenset((added, f"{adder} hand"))}
    if seg.kind == "retreat":
        return frozenset({frozenset((added, f"{adder} hand"))})
    return frozenset()


def _not_finite(bundle: Bundle) -> list[tuple[str, str]]:
    """Every segment's times, joints and carried-part poses, and every part's poses and mass,
    must be finite numbers."""
    out = []
    for seg in bundle.segments:
        arrays = {"t": seg.t, "q": seg.q} | {
            f"attached.{side}.{n}": T for side, parts in seg.attached.items() for n, T in parts.items()
        }
        out += [
            (seg.name, f"{key} holds a number that is not finite")
            for key, a in arrays.items()
            if not np.isfinite(a).all()
        ]
    for name, entry in bundle.data["parts"].items():
        for key in ("mass", "com", "T_world_start", "T_asm_part"):
            if not np.isfinite(np.asarray(entry[key], dtype=float)).all():
                out.append((f"parts.{name}.{key}", "not a finite number"))
    return out


def _disagreements(bundle: Bundle) -> list[tuple[str, str]]:
    """Masses and gravity thresholds in plan.json that differ from the bundle's task.toml."""
    task, out = bundle.task, []
    for name, entry in bundle.data["parts"].items():
        mass = task.part(name).part.mass
        if not np.isclose(float(entry["mass"]), mass, rtol=1e-9):
            out.append((f"parts.{name}.mass", f"{entry['mass']} kg, task.toml says {mass} kg"))
    thresholds = {s.part: s.threshold_deg for s in task.steps}
    for s in bundle.data["steps"]:
        if s["added"] in thresholds and not np.isclose(s["threshold_deg"], thresholds[s["added"]]):
            out.append(
                (
                    f"steps[{s['index']}].threshold_deg",
                    f"{s['threshold_deg']}, task.toml says {thresholds[s['added']]}",
                )
            )
    ordered = [s.threshold_deg for s in task.steps]
    for seg in bundle.segments:
        info = seg.gravity or {}
        stated = info.get("threshold_deg", [])
        if "parts" in info:  # a row per free direction, each naming its part
            expected = [thresholds.get(p, np.nan) for p in info["parts"]]
            if not np.allclose(stated, expected):
                out.append((f"{seg.name}.gravity", f"thresholds {stated} deg, task.toml says {expected}"))
            continue
        if stated and not np.allclose(stated, ordered[: len(stated)]):
            out.append(
                (f"{seg.name}.gravity", f"thresholds {stated} deg, task.toml says {ordered[: len(stated)]}")
            )
    return out


def _pose_error(Ta: Array, Tb: Array) -> str | None:
    """``None`` when the poses agree within the tolerances, else how far apart they are."""
    dp = float(np.linalg.norm(Ta[:3, 3] - Tb[:3, 3]))
    da = float(rotation_angle(Ta[:3, :3], Tb[:3, :3]))
    if dp <= POSE_POS_TOL and da <= POSE_ROT_TOL:
        return None
    return f"{dp * 1e3:.3f} mm, {np.degrees(da):.3f} deg"
