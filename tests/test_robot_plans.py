"""The built-in tasks on the robots other than NEXTAGE (Baxter with dualasm's gripper on its
flanges; two Panda arms with their own hands): each planned, passed by the exact re-check and
kept seated by the physics replay."""

import pytest

from dualasm.cli import main

ON = {
    "rings-baxter": "baxter",
    "blocks-baxter": "baxter",
    "rings-panda": "panda-pair",
    "fabrica-beam-panda": "panda-pair",
}


@pytest.mark.parametrize(("name", "robot"), sorted(ON.items()))
def test_planned_checked_and_replayed(built_bundle, name, robot, capsys):
    plan, folder = built_bundle(name)
    assert plan.robot.config.name == robot and plan.robot.dof == 14
    assert main(["check", str(folder)]) == 0
    assert "the bundle passes every check" in capsys.readouterr().out
    assert main(["verify", str(folder)]) == 0
    out = capsys.readouterr().out
    assert "passed" in out and f"{len(plan.task.steps)} of {len(plan.task.steps)} seats kept" in out
