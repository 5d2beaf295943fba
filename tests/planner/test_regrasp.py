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
