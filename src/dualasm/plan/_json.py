"""``plan.json`` (DESIGN §7): the one place that knows its shape. :func:`plan_json` writes a
:class:`Plan` as a dictionary, :func:`plan_from_json` reads one back (validated by the schema
first)."""

from __future__ import annotations

from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import DualasmError
from ..robot import ARMS, Robot
from ..task import Task
from ._model import Gravity, Kind, Plan, PlanPart, PlanStep, Segment
from ._schema import FORMAT
from ._stats import PlanCounts, PlanStats, StepCounts


def plan_json(plan: Plan, urdf: str = "robot/robot.urdf", config: str = "robot/robot.toml") -> dict:
    """``plan.json`` as a dictionary (``urdf``, ``config``: the robot's files in the bundle)."""
    robot = plan.robot
    return {
        "format": FORMAT,
        "task": plan.task.name,
        "seed": plan.seed,
        "status": plan.status,
        "reason": plan.reason,
        "robot": {
            "urdf": urdf,
            "config": config,
            "joints": list(robot.joint_names),
            "flange": {side: robot.arm(side).flange for side in ARMS},
            "T_flange_tcp": {side: robot.arm(side).T_flange_tcp.tolist() for side in ARMS},
        },
        "table_height": plan.table_height,
        "max_joint_step": plan.max_joint_step,
        "parts": {name: _part_json(name, p) for name, p in plan.parts.items()},
        "steps": [_step_json(s) for s in plan.steps],
        "segments": [_segment_json(s) for s in plan.segments],
        "stats": _stats_json(plan.stats),
    }


def robot_config(data: dict, folder: Path, path: Path) -> str:
    """The robot config ``data`` names (relative to the bundle ``folder``), once both the robot's
    files it names are found there (``path``: the ``plan.json``, for the error)."""
    for key in ("urdf", "config"):
        if not (folder / data["robot"][key]).is_file():
            raise DualasmError(f"{path}: robot.{key}: {data['robot'][key]} is not in the bundle")
    return data["robot"]["config"]


def plan_from_json(data: dict, task: Task, robot: Robot, path: Path | None = None) -> Plan:
    """The plan ``data`` states (valid against the schema), for the ``task`` and ``robot`` it
    was planned with (their joints and parts must be the ones ``data`` names; ``path``: where
    it was read, for the error)."""
    where = path or "plan.json"
    if list(robot.joint_names) != data["robot"]["joints"]:
        raise DualasmError(
            f"{where}: robot.joints {data['robot']['joints']} differ from the robot's "
            f"{list(robot.joint_names)}"
        )
    if set(data["parts"]) != {p.name for p in task.parts}:
        raise DualasmError(f"{where}: parts {sorted(data['parts'])} differ from task.toml's")
    return Plan(
        task=task,
        robot=robot,
        seed=int(data["seed"]),
        status=data["status"],
        reason=data.get("reason", ""),
        steps=tuple(_step_of(s) for s in data["steps"]),
        segments=tuple(_segment_of(s, robot.dof) for s in data["segments"]),
        parts={name: _part_of(p) for name, p in data["parts"].items()},
        table_height=float(data["table_height"]),
        max_joint_step=float(data["max_joint_step"]),
        stats=_stats_of(data.get("stats") or {}),
    )


def _part_json(name: str, p: PlanPart) -> dict:
    return {
        "mesh": f"parts/{name}.stl",
        "mass": p.mass,
        "com": np.asarray(p.com).tolist(),
        "T_world_start": p.T_world_start.tolist(),
        "T_asm_part": p.T_asm_part.tolist(),
    }


def _part_of(entry: dict) -> PlanPart:
    return PlanPart(
        float(entry["mass"]),
        np.asarray(entry["com"], dtype=float),
        np.asarray(entry["T_world_start"], dtype=float),
        np.asarray(entry["T_asm_part"], dtype=float),
    )


def _step_json(s: PlanStep) -> dict:
    out = {
        "index": s.index,
        "added": s.added,
        "held": list(s.held),
        "holding_arm": s.holding_arm,
        "assembling_arm": s.assembling_arm,
        "T_world_asm": s.T_world_asm.tolist(),
        "removal": s.removal.tolist(),
        "threshold_deg": s.threshold_deg,
    }
    if s.pose is not None:
        out["choice"] = {"pose": s.pose, "hold_grasp": s.hold_grasp, "add_grasp": s.add_grasp}
    elif s.add_grasp is not None:
        out["choice"] = {"add_grasp": s.add_grasp}
    if s.on_table:
        out["held_by"] = "table"
    if s.put_down:
        out["then"] = "put down"
    return out | {"counts": _plain(asdict(s.counts))}


def _step_of(entry: dict) -> PlanStep:
    choice = entry.get("choice") or {}
    return PlanStep(
        index=int(entry["index"]),
        added=entry["added"],
        held=tuple(entry["held"]),
        holding_arm=entry["holding_arm"],
        T_world_asm=np.asarray(entry["T_world_asm"], dtype=float),
        removal=np.asarray(entry["removal"], dtype=float).reshape(-1, 3),
        threshold_deg=float(entry["threshold_deg"]),
        pose=choice.get("pose"),
        hold_grasp=choice.get("hold_grasp"),
        add_grasp=choice.get("add_grasp"),
        counts=_step_counts(entry.get("counts") or {}),
        on_table=entry.get("held_by") == "table",
        put_down=entry.get("then") == "put down",
    )


def _segment_json(s: Segment) -> dict:
    attached = {
        side: (
            {"parts": list(parts), "T_tcp_part": {n: T.tolist() for n, T in parts.items()}} if parts else None
        )
        for side, parts in ((side, s.attached[side]) for side in ARMS)
    }
    return {
        "name": s.name,
        "step": s.step,
        "kind": str(s.kind),
        "arm": s.arm,
        "t": s.times.tolist(),
        "q": s.q.tolist(),
        "attached": attached,
        "gravity": None if s.gravity is None else _gravity_json(s.gravity),
        "gripper": {side: s.opening[side] for side in ARMS if side in s.opening},
    } | ({"also": str(s.also)} if s.also else {})


def _segment_of(entry: dict, dof: int) -> Segment:
    attached = {
        side: {
            n: np.asarray(T, dtype=float)
            for n, T in (entry["attached"][side] or {"T_tcp_part": {}})["T_tcp_part"].items()
        }
        for side in ARMS
    }
    return Segment(
        name=entry["name"],
        step=int(entry["step"]),
        kind=Kind(entry["kind"]),
        arm=entry.get("arm") or entry["name"].split("/")[1],
        q=np.asarray(entry["q"], dtype=float).reshape(-1, dof),
        attached=attached,
        opening=dict(entry.get("gripper") or {}),
        gravity=_gravity_of(entry.get("gravity")),
        t=np.asarray(entry["t"], dtype=float),
        also=Kind(entry["also"]) if entry.get("also") else None,
    )


def _gravity_json(g: Gravity) -> dict:
    out = {
        "frame_part": g.frame_part,
        "removal": g.removal.tolist(),
        "threshold_deg": g.threshold_deg.tolist(),
    }
    return out | ({"parts": list(g.parts)} if g.parts else {})


def _gravity_of(entry: dict | None) -> Gravity | None:
    if entry is None:
        return None
    return Gravity(
        entry["frame_part"],
        np.asarray(entry["removal"], dtype=float).reshape(-1, 3),
        np.atleast_1d(np.asarray(entry["threshold_deg"], dtype=float)),
        tuple(entry.get("parts", ())),
    )


def _stats_json(s: PlanStats) -> dict:
    return {
        "wall_s": s.wall_s,
        "process_s": s.process_s,
        "process_s_first_step": dict(s.first_step),
        "process_s_later_steps": dict(s.later_steps),
        "counts": _plain(asdict(s.counts)),
    }


def _stats_of(entry: dict) -> PlanStats:
    return PlanStats(
        wall_s=float(entry.get("wall_s", 0.0)),
        first_step=dict(entry.get("process_s_first_step") or {}),
        later_steps=dict(entry.get("process_s_later_steps") or {}),
        counts=_plan_counts(entry.get("counts") or {}),
    )


def _step_counts(entry: dict) -> StepCounts:
    known = _known(StepCounts, entry)
    known["chosen_from"] = tuple(known.get("chosen_from", (0, 0)))
    return StepCounts(**known)


def _plan_counts(entry: dict) -> PlanCounts:
    known = _known(PlanCounts, entry)
    for key in ("assembly_poses_per_step", "regrasps"):
        known[key] = tuple(known.get(key, ()))
    return PlanCounts(**known)


def _known(cls, entry: dict) -> dict[str, Any]:
    """The entries of ``entry`` that are fields of the dataclass ``cls`` (a reader of a newer
    bundle skips what it does not know)."""
    return {k: v for k, v in entry.items() if k in cls.__dataclass_fields__}


def _plain(value):
    """``value`` with tuples as lists and numpy scalars as Python numbers (for JSON)."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value
