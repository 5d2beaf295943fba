from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from dualasm.robot import Robot


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)


@pytest.fixture(scope="session")
def nextage() -> Robot:
    return Robot.load("nextage")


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
