"""Fixtures shared by the tests: the robot, its sphere model, and the scenes the collision and
motion tests run in (a task's parts on the table with a part in each hand; the holding arm
carrying a base with its first part placed, between states that keep that part seated); the
small CAD product the init tests write as meshes."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
import trimesh
from cad import box  # tests/ is on sys.path (pytest puts conftest.py's folder there)

from dualasm.collision import Attachment, FastChecker, Obstacle, SphereModel
from dualasm.geometry import invert, make_pose, rpy_to_matrix
from dualasm.gravity import HeldGravity
from dualasm.motion import ArmCheck
from dualasm.planner import SelectConfig, Setting, StepContext, grasp_candidates
from dualasm.robot import Robot
from dualasm.space import GASpace
from dualasm.task import load_task


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)


@pytest.fixture(scope="session")
def nextage() -> Robot:
    return Robot.load("nextage")


@pytest.fixture(scope="session")
def model(nextage) -> SphereModel:
    return SphereModel.for_robot(nextage)


@pytest.fixture(scope="session")
def task_scene(nextage):
    """``scene(task_name, rng) -> (obstacles, attached)``: the table and a task's parts but the
    first two at their start poses, the base in the left hand and the next part in the right,
    each held at a random orientation just past the TCP."""

    def scene(task_name: str, rng: np.random.Generator):
        task = load_task(task_name)
        h = nextage.config.table.height
        obstacles = [Obstacle.table(nextage.config.table)]
        obstacles += [Obstacle.part(p.part, task.T_world_start(p.name, h)) for p in task.parts[2:]]

        def held(part):
            R = rpy_to_matrix(rng.uniform(-np.pi, np.pi, 3))
            return make_pose(R, np.array([0.02, 0.0, 0.0]) - R @ part.mesh.bounds.mean(axis=0))

        first, second = task.parts[0].part, task.parts[1].part
        return obstacles, [Attachment("left", first, held(first)), Attachment("right", second, held(second))]

    return scene


@pytest.fixture(scope="session")
def random_configurations(nextage):
    """``configurations(n, rng) -> (n, dof)``: half near home (the arms close to each other, the
    body and the table), half uniform in the limits, the waist within ±0.3 rad."""

    def configurations(n: int, rng: np.random.Generator) -> np.ndarray:
        near = nextage.home + rng.normal(0.0, 0.5, (n // 2, nextage.dof))
        q = np.vstack([near, nextage.sample(n - n // 2, rng)])
        q[:, 0] = rng.uniform(-0.3, 0.3, n)
        return np.clip(q, nextage.lower, nextage.upper)

    return configurations


@dataclass(frozen=True, eq=False)
class HeldScene:
    """The left arm holding a task's base (by a holding grasp the planner could choose at step 1)
    with the first part placed on it, the other parts on the table."""

    check: ArmCheck
    gravity: HeldGravity | None
    """The first part's constraint."""
    starts: np.ndarray
    goals: np.ndarray
    """``(n, 7)`` arm states that keep the first part seated."""


@pytest.fixture(scope="session")
def held_scene(nextage, model):
    """``scene(task_name, n, seed) -> HeldScene``."""

    def scene(task_name: str, n: int, seed: int) -> HeldScene:
        rng = np.random.default_rng(seed)
        task = load_task(task_name)
        ga = GASpace.build(task, nextage.arm("left").gripper)
        setting = Setting.at_start(task, nextage, model, ga, SelectConfig())
        holdable = grasp_candidates(StepContext(setting, 1, "left"), set(), set(), None).hold
        grasps = setting.grasps[task.base.name]
        T_tcp_asm = invert(grasps.T_part_tcp[rng.choice(np.flatnonzero(holdable))])
        first = task.steps[0]
        attached = [
            Attachment("left", task.base.part, T_tcp_asm),
            Attachment("left", task.part(first.part).part, T_tcp_asm @ first.T_asm_part),
        ]
        resting = [Obstacle.part(p.part, setting.layout[p.name]) for p in task.parts[2:]]
        checker = FastChecker(nextage, model, [setting.table, *resting], attached)
        gravity = HeldGravity(nextage, "left", T_tcp_asm, first.removal[None], [first.threshold_deg])
        check = ArmCheck(checker, "left", nextage.home, gravity)
        states = []
        while len(states) < 2 * n:
            q = gravity.project(check.sample(rng), target=0.05)
            if q is not None and check(q[None])[0] == 0:
                states.append(q)
        return HeldScene(check, gravity, np.array(states[:n]), np.array(states[n:]))

    return scene


@pytest.fixture(scope="session")
def built_bundle(nextage, tmp_path_factory):
    """``built(task_name) -> (plan, folder)``: a built-in task planned once per session (seed 0)
    and its bundle; copy the folder before changing anything in it."""
    from dualasm.plan import write_bundle
    from dualasm.planner import plan_task

    built: dict = {}

    def build(name: str):
        if name not in built:
            task = load_task(name)
            robot = nextage if task.robot == "nextage" else Robot.load(task.robot)
            plan = plan_task(task, robot, seed=0)
            assert plan.status == "solved", plan.reason
            folder = tmp_path_factory.mktemp(name) / name
            write_bundle(plan, folder)
            built[name] = (plan, folder)
        return built[name]

    return build


MINIMAL_TASK = """\
name = "minimal"
robot = "nextage"

[[parts]]
name = "plate"
builder = "plate"
start = { xyz = [0.30, 0.18, 0.0] }

[[parts]]
name = "block"
builder = "block"
start = { xyz = [0.30, -0.15, 0.0], rpy_deg = [0, 0, 0] }

[[steps]]
part = "block"
pose = { xyz = [0.0, 0.0, 0.012] }
removal = [0.0, 0.0, 1.0]
"""


@pytest.fixture
def write_task(tmp_path: Path):
    """Write a task file: the minimal valid task with text replacements applied."""

    def write(*replacements: tuple[str, str], text: str = MINIMAL_TASK) -> Path:
        for old, new in replacements:
            assert old in text, f"test setup: {old!r} not in the task text"
            text = text.replace(old, new, 1)
        path = tmp_path / "task.toml"
        path.write_text(text)
        return path

    return write


# The small CAD product the init tests share: a plate with a square blind hole, a block resting
# on it, a peg in the hole.
def _write_product(folder, scale: float) -> None:
    """The product in file units of ``scale`` per metre (1000: mm)."""
    plate = box((0.12, 0.08, 0.02), (0, 0, -0.01))
    plate = trimesh.boolean.difference(
        [plate, box((0.0124, 0.0124, 0.016), (0.03, 0, -0.006))], engine="manifold"
    )
    meshes = {
        "plate": plate,
        "block": box((0.03, 0.03, 0.02), (-0.03, 0, 0.01)),
        "peg": box((0.012, 0.012, 0.04), (0.03, 0, 0.006)),
    }
    folder.mkdir()
    for name, m in meshes.items():
        m.apply_scale(scale)
        m.export(folder / f"{name}.stl")


@pytest.fixture
def write_product():
    """Writes the product as STL files into a new folder, in file units of ``scale`` per metre."""
    return _write_product
