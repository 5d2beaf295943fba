import numpy as np

from dualasm.collision import SphereModel
from dualasm.planner import RegraspConfig, SelectConfig, Setting, plan_regrasps, plan_task
from dualasm.space import GASpace
from dualasm.task import load_task


def _regrasps(task, robot):
    ga = GASpace.build(task, robot.arm("left").gripper)
    setting = Setting.at_start(task, robot, SphereModel.for_robot(robot), ga, SelectConfig())
    return plan_regrasps(setting, np.random.default_rng(0), 0.05, RegraspConfig())


def test_a_part_on_its_head_is_turned_over_first(nextage):
    task = load_task("regrasp")
    layout, hops, stuck = _regrasps(task, nextage)
    assert [h.part for h in hops] == ["bolt"] and not stuck
    # the bolt ends on another face: its head (the part frame's -z side) no longer down
    T0, T1 = hops[0].T_from, hops[-1].T_to
    assert T0[2, 2] > 0.99 and T1[2, 2] < 0.0
    assert np.allclose(layout["bolt"], T1)
    # the other parts need no regrasp and keep their start poses
    h = nextage.config.table.height
    for name in ("block", "washer"):
        assert np.array_equal(layout[name], task.T_world_start(name, h))


def test_regrasp_task_is_planned_with_the_regrasp_first(nextage):
    plan = plan_task(load_task("regrasp"), nextage, seed=0)
    assert plan.status == "solved", plan.reason
    kinds = [s.kind for s in plan.segments]
    first_step = next(i for i, s in enumerate(plan.segments) if s.step == 1)
    assert "regrasp" in kinds[:first_step] and all(s.step == 0 for s in plan.segments[:first_step])
    assert plan.stats.counts.regrasps == ("bolt",)


def test_a_bolt_the_right_way_up_needs_no_regrasp(nextage):
    # the same task, but the bolt starts standing on its shank, head up
    from dataclasses import replace

    task = load_task("regrasp")
    up = task.part("bolt").T_table_start.copy()
    flip = np.diag([1.0, -1.0, -1.0])
    up[:3, :3] = flip
    up[2, 3] = 0.066  # standing on its shank tip, head up
    parts = tuple(replace(p, T_table_start=up) if p.name == "bolt" else p for p in task.parts)
    _, hops, _ = _regrasps(replace(task, parts=parts), nextage)
    assert hops == []


def _crowded(task):
    """``regrasp`` with the washer 45 mm from the bolt along x and y: the bolt lying on its shank
    (66 mm long, 50 mm across the head) meets the washer's box at the bolt's spot at every yaw."""
    from dataclasses import replace

    washer = task.part("washer").T_table_start.copy()
    washer[:2, 3] = task.part("bolt").T_table_start[:2, 3] + [-0.045, 0.045]
    parts = tuple(replace(p, T_table_start=washer) if p.name == "washer" else p for p in task.parts)
    return replace(task, parts=parts)


def test_a_bolt_crowded_at_its_spot_is_turned_over_at_another(nextage, tmp_path, capsys):
    from dataclasses import replace

    from dualasm.cli import main
    from dualasm.plan import write_bundle
    from dualasm.planner import PlanConfig

    task = _crowded(load_task("regrasp"))
    own_spot = replace(PlanConfig().for_task(task), regrasp=RegraspConfig(spots=0))
    alone = plan_task(task, nextage, seed=0, config=own_spot)
    assert alone.status == "failed" and "no regrasp through the stable placements" in alone.reason
    layout, hops, stuck = _regrasps(task, nextage)
    assert [h.part for h in hops] == ["bolt"] and not stuck
    start, end = hops[0].T_from, hops[-1].T_to
    assert end[2, 2] < 0.0  # turned over
    bolt, washer = task.part("bolt").part, task.part("washer").part
    com = [(T[:3, :3] @ bolt.com + T[:3, 3])[:2] for T in (start, end)]
    assert np.linalg.norm(com[1] - com[0]) > 0.01  # at another spot
    lying = bolt.mesh.vertices @ end[:3, :3].T + end[:3, 3]
    there = washer.mesh.vertices + layout["washer"][:3, 3]
    apart = np.maximum(there.min(axis=0) - lying.max(axis=0), lying.min(axis=0) - there.max(axis=0))
    assert apart[:2].max() >= RegraspConfig().clearance  # clear of the washer
    plan = plan_task(task, nextage, seed=0)
    assert plan.status == "solved", plan.reason
    assert plan.stats.counts.regrasps == ("bolt",)
    write_bundle(plan, tmp_path / "crowded")
    assert main(["check", str(tmp_path / "crowded")]) == 0
    assert main(["verify", str(tmp_path / "crowded")]) == 0
    assert "2 of 2 seats kept" in capsys.readouterr().out
