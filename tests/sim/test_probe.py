"""The probe: a block on a plate slides where friction says it must (tan(tilt) = mu), and a
task file gets the thresholds it suggests without losing its comments."""

from __future__ import annotations

import numpy as np
import pytest

from dualasm.errors import DualasmError
from dualasm.sim import ProbeConfig, probe_task, tilt_until_left
from dualasm.task import load_task, with_step_thresholds


@pytest.mark.parametrize("mu", [0.3, 0.6])
def test_a_block_on_a_plate_slides_at_the_friction_angle(mu):
    task = load_task("blocks")
    left = tilt_until_left(task, 1, np.array([1.0, 0.0, 0.0]), friction=mu)
    assert left is not None
    tilt = 180.0 - left
    assert np.degrees(np.arctan(mu)) - 1.0 < tilt < np.degrees(np.arctan(mu)) + 4.0  # + the 5 mm it slides


def test_probe_suggests_a_margin_above_where_each_part_left():
    results = probe_task(load_task("rings"), ProbeConfig(axes=2, margin_deg=7.0))
    assert [r.part for r in results] == ["ring1", "ring2"]
    for r in results:
        assert r.left_at_deg is not None and r.suggested_deg is not None
        assert 20.0 < r.left_at_deg < 90.0  # a ring on a branch holds past horizontal, not upside down
        assert np.isclose(r.suggested_deg, r.left_at_deg + 7.0)


TASK = """# a comment that must stay
name = "t"

[[steps]]   # first
part = "a"
removal = [0, 0, 1]
threshold_deg = 90.0   # old

[[steps]]
part = "b"
removal = [0, 0, 1]

[other]
x = 1
"""


def test_thresholds_are_written_into_the_steps_keeping_the_rest():
    out = with_step_thresholds(TASK, {"a": (161.84, "probed"), "b": (70.0, "")})
    assert "# a comment that must stay" in out and "[[steps]]   # first" in out and "[other]\nx = 1" in out
    assert "threshold_deg = 161.8  # probed\n" in out and "# old" not in out
    import tomllib

    steps = tomllib.loads(out)["steps"]
    assert [s["threshold_deg"] for s in steps] == [161.8, 70.0]
    assert out.count("threshold_deg") == 2
    with pytest.raises(DualasmError, match="no \\[\\[steps\\]\\] table adds c"):
        with_step_thresholds(TASK, {"c": (100.0, "")})
