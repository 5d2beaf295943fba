"""The numbered examples run as written (each in a fresh interpreter, as a user would run them)."""

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).parents[1] / "examples"


@pytest.mark.parametrize(
    ("script", "args", "expected"),
    [
        ("01_task.py", ["rings"], "step 2: ring2"),
        ("02_grasps.py", ["rings"], "stable placements"),
        ("03_kinematics.py", [], "targets solved"),
        ("04_assembly_space.py", ["blocks"], "after the gravity filter"),
        ("05_motion.py", ["blocks"], "the part stays seated"),
        ("06_full_plan.py", ["peg", "0"], "check ok"),
    ],
)
def test_example_runs(script, args, expected):
    done = subprocess.run(
        [sys.executable, str(EXAMPLES / script), *args],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    assert expected in done.stdout, done.stdout
