"""The plan bundle (DESIGN §7): a self-contained folder with ``plan.json``, the task as planned
(``task.toml``, meshes under ``parts/``) and the robot (``robot/``). Written from a planner
:class:`~dualasm.planner.Plan`, read back into a :class:`Bundle`."""

from __future__ import annotations

import json
import re
import shutil
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np
import tomli_w

from ..errors import DualasmError
from ..files import read_json
from ..geometry import Array, matrix_to_rpy
from ..gravity import removal_angles
from ..parts import save_pieces
from ..planner import Plan
from ..robot import ARMS, Robot
from ..robot._urdf import resolve_mesh
from ..task import Task, load_task
from ._output import check_out_folder, task_inputs, write_atomically
from ._schema import FORMAT, validate


@dataclass(frozen=True, eq=False)
class BundleSegment:
    name: str
    step: int
    kind: str
    t: np.ndarray = field(repr=False)
    """``(m,)`` seconds from the start of the plan."""
    q: np.ndarray = field(repr=False)
    """``(m, dof)`` joint vectors in the order of ``robot.joints``."""
    attached: dict[str, dict[str, Array]] = field(repr=False)
    """Per arm: part name -> ``T_tcp_part``."""
    gravity: dict | None = None
    opening: dict[str, float] = field(default_factory=dict)
    """Per arm, the jaw opening [m] (``gripper`` in plan.json; absent: the robot config's)."""


@dataclass(frozen=True, eq=False)
class Bundle:
    folder: Path
    data: dict = field(repr=False)
    """``plan.json`` as read (validated against the schema)."""
    task: Task
    robot: Robot
    segments: list[BundleSegment] = field(repr=False)

    @property
    def status(self) -> str:
        return self.data["status"]

    def carried(self, seg: BundleSegment) -> dict[str, tuple[str, Array]]:
        """Per part a hand carries through ``seg``: that hand, and the part's world poses
        ``(m, 4, 4)`` at the segment's waypoints, by forward kinematics."""
        robot = self.robot
        Ts = robot.fk(seg.q, seg.opening)
        out = {}
        for side in ARMS:
            T_tcp = Ts[:, robot.flange_index[side]] @ robot.arm(side).T_flange_tcp
            for name, T in seg.attached[side].items():
                out[name] = (side, T_tcp @ T)
        return out

    def loose(self, carried: dict[str, tuple[str, Array]]) -> list[LooseParts]:
        """Where gravity matters in a segment whose carried parts are ``carried`` (see
        :meth:`carried`): while a hand carries the base, the loose parts seated on it in that
        hand (``Task.seated``: every placed part, or with cones those with a free direction),
        each with the angles [deg] ``(m,)`` to gravity of its free direction nearest gravity at
        the segment's waypoints, its threshold, and that direction in the world ``(m, 3)``."""
        base = self.task.base.name
        holder = carried.get(base, (None,))[0]
        if holder is None:
            return []
        R = carried[base][1][:, :3, :3]
        placed = sum(carried.get(s.part, (None,))[0] == holder for s in self.task.steps)
        out = []
        for s in self.task.seated(placed):
            angles = removal_angles(R, s.directions)  # (m, k)
            worst = np.argmin(angles, axis=1)
            rows = np.arange(len(R))
            world = np.einsum("mij,mj->mi", R, s.directions[worst])
            out.append(LooseParts(s.part, angles[rows, worst], s.threshold_deg, world))
        return out


class LooseParts(NamedTuple):
    """A part seated on a carried sub-assembly, at each waypoint of a segment."""

    part: str
    angle_deg: Array
    """``(m,)`` removal direction to gravity [deg]."""
    threshold_deg: float
    removal_world: Array
    """``(m, 3)`` the removal direction in the world."""


def write_bundle(plan: Plan, folder: str | Path, *, force: bool = False) -> Path:
    """Write ``plan`` as a bundle to ``folder`` and return the path of its ``plan.json``. The
    folder must be new or empty, or hold a bundle to replace (``force``), and must not hold the
    task's own inputs (see :func:`check_out_folder`); the bundle appears whole or not at all."""
    target = check_out_folder(folder, force=force, inputs=task_inputs(plan.task))
    urdf, config = _robot_files(plan.robot)
    try:  # before writing anything: JSON has no NaN or infinity
        text = json.dumps(plan_json(plan, urdf, config), indent=1, allow_nan=False)
    except ValueError:
        raise DualasmError(
            f"{plan.task.name}: the plan holds a number that is not finite; not written"
        ) from None

    def write(tmp: Path) -> None:
        (tmp / "parts").mkdir()
        (tmp / "robot").mkdir()
        _write_robot(plan.robot, tmp / "robot")
        for p in plan.task.parts:
            p.part.mesh.export(tmp / "parts" / f"{p.name}.stl")
            save_pieces(tmp / "parts" / f"{p.name}_pieces.npz", list(p.part.pieces))  # read back, not redone
        (tmp / "task.toml").write_text(_task_toml(plan.task, config), encoding="utf-8")
        (tmp / "plan.json").write_text(text, encoding="utf-8")

    write_atomically(target, write)
    return target / "plan.json"


def plan_json(plan: Plan, urdf: str = "robot/robot.urdf", config: str = "robot/robot.toml") -> dict:
    """``plan.json`` as a dictionary (``urdf``, ``config``: the robot's files in the bundle)."""
    task, robot = plan.task, plan.robot
    h = robot.config.table.height
    parts = {
        p.name: {
            "mesh": f"parts/{p.name}.stl",
            "mass": p.part.mass,
            "com": np.asarray(p.part.com).tolist(),
            "T_world_start": task.T_world_start(p.name, h).tolist(),
            "T_asm_part": task.T_asm_part(p.name).tolist(),
        }
        for p in task.parts
    }
    names = [p.name for p in task.parts]
    steps = []
    for c in plan.choices:
        if c.chosen is None:
            continue
        s = task.steps[c.step - 1]
        steps.append(
            {
                "index": s.index,
                "added": s.part,
                "held": names[: names.index(s.part)],
                "holding_arm": c.holding_arm,
                "assembling_arm": "right" if c.holding_arm == "left" else "left",
                "T_world_asm": c.chosen.T_world_asm.tolist(),
                "removal": [s.removal.tolist()],
                "threshold_deg": s.threshold_deg,
            }
        )
    segments = []
    for ts in plan.segments:
        s = ts.segment
        attached = {
            side: (
                {
                    "parts": list(s.attached[side]),
                    "T_tcp_part": {n: T.tolist() for n, T in s.attached[side].items()},
                }
                if s.attached[side]
                else None
            )
            for side in ARMS
        }
        segments.append(
            {
                "name": s.name,
                "step": s.step,
                "kind": s.kind,
                "t": ts.t.tolist(),
                "q": ts.q.tolist(),
                "attached": attached,
                "gravity": s.gravity,
                "gripper": {side: s.opening[side] for side in ARMS if side in s.opening},
            }
        )
    return {
        "format": FORMAT,
        "task": task.name,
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
        "table_height": h,
        "max_joint_step": plan.config.max_joint_step,
        "parts": parts,
        "steps": steps,
        "segments": segments,
        "stats": _jsonable(plan.stats),
    }


def bundle_of(plan: Plan) -> Bundle:
    """``plan`` as the bundle :func:`write_bundle` would write, without writing it (its folder is
    the current one): what a reader of bundles, such as the physics replay, can judge at once."""
    segments = [
        BundleSegment(
            ts.segment.name,
            ts.segment.step,
            ts.segment.kind,
            ts.t,
            ts.q,
            {side: dict(ts.segment.attached[side]) for side in ARMS},
            ts.segment.gravity,
            dict(ts.segment.opening),
        )
        for ts in plan.segments
    ]
    return Bundle(Path("."), plan_json(plan), plan.task, plan.robot, segments)


def read_bundle(folder: str | Path) -> Bundle:
    """Read and validate a bundle: ``plan.json`` against the schema, the task and robot it names."""
    folder = Path(folder)
    path = folder / "plan.json"
    if not path.is_file():
        raise DualasmError(f"{folder}: no plan.json here (expected a folder written by `dualasm plan`)")
    data = read_json(path)
    if not isinstance(data, dict):
        raise DualasmError(f"{path}: found {type(data).__name__}; expected a JSON object (a plan)")
    validate(data, path)
    for key in ("urdf", "config"):
        if not (folder / data["robot"][key]).is_file():
            raise DualasmError(f"{path}: robot.{key}: {data['robot'][key]} is not in the bundle")
    task = load_task(folder / "task.toml")
    if task.cones:  # the free cones from the bundle's own meshes, as the planner worked them out
        from ..precedence import with_free_cones

        task = with_free_cones(task)
    robot = Robot.load(folder / data["robot"]["config"])
    if list(robot.joint_names) != data["robot"]["joints"]:
        raise DualasmError(
            f"{path}: robot.joints {data['robot']['joints']} differ from the robot's "
            f"{list(robot.joint_names)}"
        )
    if set(data["parts"]) != {p.name for p in task.parts}:
        raise DualasmError(f"{path}: parts {sorted(data['parts'])} differ from task.toml's")
    segments = [
        BundleSegment(
            s["name"],
            s["step"],
            s["kind"],
            np.asarray(s["t"], dtype=float),
            np.asarray(s["q"], dtype=float).reshape(-1, robot.dof),
            {
                side: {
                    n: np.asarray(T)
                    for n, T in (s["attached"][side] or {"T_tcp_part": {}})["T_tcp_part"].items()
                }
                for side in ARMS
            },
            s.get("gravity"),
            dict(s.get("gripper") or {}),
        )
        for s in data["segments"]
    ]
    return Bundle(folder, data, task, robot, segments)


def _robot_files(robot: Robot) -> tuple[str, str]:
    """The URDF and the robot config as the bundle holds them, relative to the bundle."""
    if robot.config.source is None:
        raise DualasmError(f"robot {robot.config.name}: no config file to write into the bundle")
    return f"robot/{Path(robot.config.urdf).name}", f"robot/{Path(robot.config.source).stem}.toml"


def _write_robot(robot: Robot, folder: Path) -> None:
    """Copy the URDF (and the mesh files it names by relative path) and the robot config, its
    ``urdf`` key pointing at the copy, into ``folder`` (names of :func:`_robot_files`). A mesh
    named ``package://PKG/REST`` goes to ``PKG/REST`` beside the URDF, where it is looked for."""
    src = Path(robot.config.urdf)
    shutil.copyfile(src, folder / src.name)
    for name in sorted(set(re.findall(r'filename="([^"]+)"', src.read_text()))):
        if name.startswith("package://"):
            target = folder / name.removeprefix("package://")
        elif "://" in name or Path(name).is_absolute():
            continue
        else:
            target = folder / name
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(resolve_mesh(name, src), target)
    config = tomllib.loads(Path(str(robot.config.source)).read_text())
    config["urdf"] = src.name
    (folder / Path(_robot_files(robot)[1]).name).write_text(tomli_w.dumps(config))


def _task_toml(task: Task, config: str) -> str:
    def pose(T: Array) -> dict:
        return {"xyz": T[:3, 3].tolist(), "rpy_deg": np.degrees(matrix_to_rpy(T[:3, :3])).tolist()}

    data: dict = {"name": task.name, "description": task.description, "robot": config}
    if task.holding_arm is not None:
        data["holding_arm"] = task.holding_arm
    data["gravity"] = {"threshold_deg": task.threshold_deg, **({"cones": True} if task.cones else {})}
    if task.space:
        data["space"] = dict(task.space)
    data["parts"] = [
        {
            "name": p.name,
            "mesh": f"parts/{p.name}.stl",
            "pieces": f"parts/{p.name}_pieces.npz",
            "mass": p.part.mass,
            "start": pose(p.T_table_start),
        }
        for p in task.parts
    ]
    data["steps"] = [
        {
            "part": s.part,
            "pose": pose(s.T_asm_part),
            "removal": s.removal.tolist(),
            "insert_distance": s.insert_distance,
            "threshold_deg": s.threshold_deg,
        }
        for s in task.steps
    ]
    head = f"# {task.name} as planned: every part's mesh is under parts/ (written by dualasm)\n"
    return head + tomli_w.dumps(data)


def _jsonable(value):
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return value
