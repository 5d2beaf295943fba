"""The plan bundle (DESIGN §7): a self-contained folder with ``plan.json``, the task as planned
(``task.toml``, meshes under ``parts/``) and the robot (``robot/``). Written from a
:class:`Plan`, read back into one."""

from __future__ import annotations

import json
import re
import shutil
import tomllib
from pathlib import Path

import numpy as np
import tomli_w

from ..errors import DualasmError
from ..files import read_json
from ..geometry import Array, matrix_to_rpy
from ..parts import save_pieces
from ..robot import Robot, mount_key, resolve_mesh, robot_urdf_xml
from ..task import Task, load_task
from ._json import plan_from_json, plan_json, robot_config
from ._model import Plan
from ._output import check_out_folder, task_inputs, write_atomically
from ._schema import validate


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


def read_bundle(folder: str | Path) -> Plan:
    """Read and validate a bundle: ``plan.json`` against the schema, the task and robot it names."""
    folder = Path(folder)
    path = folder / "plan.json"
    if not path.is_file():
        raise DualasmError(f"{folder}: no plan.json here (expected a folder written by `dualasm plan`)")
    data = read_json(path)
    if not isinstance(data, dict):
        raise DualasmError(f"{path}: found {type(data).__name__}; expected a JSON object (a plan)")
    validate(data, path)
    config = folder / robot_config(data, folder, path)
    task = load_task(folder / "task.toml")
    if task.cones:  # the free cones from the bundle's own meshes, as the planner worked them out
        from ..precedence import with_free_cones

        task = with_free_cones(task)
    return plan_from_json(data, task, Robot.load(config), path)


def _robot_files(robot: Robot) -> tuple[str, str]:
    """The URDF of the robot as planned and the robot config, relative to the bundle. Where the
    config mounts dualasm's gripper, that URDF (``NAME.planned.urdf``) has the mount in it, for
    tools that read the URDF alone; the config names the robot's own file, which it mounts on."""
    if robot.config.source is None:
        raise DualasmError(f"robot {robot.config.name}: no config file to write into the bundle")
    urdf = Path(_urdf_name(robot))
    planned = f"{urdf.stem}.planned.urdf" if mount_key(robot.config) else urdf.name
    return f"robot/{planned}", f"robot/{Path(robot.config.source).stem}.toml"


def _urdf_name(robot: Robot) -> str:
    """The URDF's file name in the bundle: its own, or the robot's name where the config
    composed it (a file in the cache)."""
    return f"{robot.config.name}.urdf" if robot.config.composed else Path(robot.config.urdf).name


def _write_robot(robot: Robot, folder: Path) -> None:
    """Copy the URDF (and the mesh files it names by relative path) and the robot config, its
    ``urdf`` key pointing at the copy, into ``folder``, with the URDF as planned where the config
    mounts a gripper (names of :func:`_robot_files`). A mesh named ``package://PKG/REST`` goes to
    ``PKG/REST`` beside the URDF, where it is looked for."""
    src, name = Path(robot.config.urdf), _urdf_name(robot)
    shutil.copyfile(src, folder / name)
    planned = Path(_robot_files(robot)[0]).name
    if planned != name:
        (folder / planned).write_text(robot_urdf_xml(robot.config), encoding="utf-8")
    for mesh in sorted(set(re.findall(r'filename="([^"]+)"', src.read_text()))):
        if mesh.startswith("package://"):
            target = folder / mesh.removeprefix("package://")
        elif "://" in mesh or Path(mesh).is_absolute():
            continue
        else:
            target = folder / mesh
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(resolve_mesh(mesh, src), target)
    config = tomllib.loads(Path(str(robot.config.source)).read_text())
    config.pop("compose", None)  # the bundle's URDF is the composed one
    config["urdf"] = name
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
