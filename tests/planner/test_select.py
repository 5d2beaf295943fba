import numpy as np
import pytest

from dualasm.collision import Attachment, ExactChecker, Obstacle
from dualasm.geometry import invert
from dualasm.gravity import gravity_ok
from dualasm.planner import SelectConfig, Setting, select_all, select_step
from dualasm.space import GASpace, SpaceConfig
from dualasm.task import load_task


def _setting(task, robot, model, **config) -> Setting:
    ga = GASpace.build(task, robot.arm("left").gripper)
    return Setting.at_start(task, robot, model, ga, SelectConfig(**config))


def _tcp_error(robot, q, side, T):
    reached = robot.tcp(q, side)[0]
    return np.linalg.norm(reached[:3, 3] - T[:3, 3])


@pytest.mark.parametrize("name", ["rings", "wheel", "peg", "bearing"])
def test_every_step_gets_a_sound_choice(name, nextage, model):
    task = load_task(name)
    setting = _setting(task, nextage, model)
    ga = setting.ga
    choices = select_all(setting, rng=np.random.default_rng(0))
    assert [c.status for c in choices] == ["solved"] * len(task.steps)
    names = [p.name for p in task.parts]
    hold_set = ga.grasps[names[0]].with_flips()
    for choice in choices:
        c = choice.chosen
        assert c is not None
        step = task.steps[choice.step - 1]
        holder = choice.holding_arm
        adder = "right" if holder == "left" else "left"
        add_set = ga.grasps[step.part].with_flips()
        assert c.hold_grasp == choices[0].chosen.hold_grasp  # the holding hand keeps its grasp
        # the configurations reach the poses they stand for
        T_hold = c.T_world_asm @ hold_set.T_part_tcp[c.hold_grasp]
        T_ins = c.T_world_asm @ task.T_asm_part(step.part) @ add_set.T_part_tcp[c.add_grasp]
        T_pre = T_ins.copy()
        T_pre[:3, 3] += c.T_world_asm[:3, :3] @ step.removal * step.insert_distance
        assert _tcp_error(nextage, c.q_assembly, holder, T_hold) < 1e-3
        assert _tcp_error(nextage, c.q_assembly, adder, T_pre) < 1e-3
        assert _tcp_error(nextage, c.q_insert, adder, T_ins) < 1e-3
        T_pick = task.T_world_start(step.part, nextage.config.table.height) @ add_set.T_part_tcp[c.add_grasp]
        assert _tcp_error(nextage, c.q_pick_add, adder, T_pick) < 1e-3
        # gravity keeps every part placed so far, and the one just added, at this pose
        placed = task.steps[: choice.step]
        assert gravity_ok(
            c.T_world_asm[None, :3, :3],
            np.array([s.removal for s in placed]),
            np.array([s.threshold_deg for s in placed]),
        )[0]
        # both arms with their loads at the pre-insertion pose: free by coal's exact check
        present = names[: names.index(step.part)]
        loads = [
            Attachment(
                holder,
                task.part(n).part,
                invert(hold_set.T_part_tcp[c.hold_grasp]) @ task.T_asm_part(n),
            )
            for n in present
        ]
        loads.append(Attachment(adder, task.part(step.part).part, invert(add_set.T_part_tcp[c.add_grasp])))
        exact = ExactChecker(nextage, model, [Obstacle.table(nextage.config.table)], loads)
        assert exact.collision_free(c.q_assembly[None])[0]
        assert choice.seconds["total"] > 0 and choice.counts.poses_tried >= 1


def test_same_seed_same_choices(nextage, model):
    setting = _setting(load_task("rings"), nextage, model)
    a = [c.chosen for c in select_all(setting, rng=np.random.default_rng(4))]
    b = [c.chosen for c in select_all(setting, rng=np.random.default_rng(4))]
    assert all(c is not None for c in a + b)
    assert [(c.pose, c.hold_grasp, c.add_grasp) for c in a] == [
        (c.pose, c.hold_grasp, c.add_grasp) for c in b
    ]
    assert np.array_equal(a[-1].q_assembly, b[-1].q_assembly)


def test_an_unmeetable_threshold_fails_with_a_reason(nextage, model, write_task):
    path = write_task(("removal = [0.0, 0.0, 1.0]", "removal = [0.0, 0.0, 1.0]\nthreshold_deg = 180.0"))
    c = select_step(_setting(load_task(path), nextage, model), 1, "left", rng=np.random.default_rng(0))
    assert c.status == "failed" and "no assembly pose keeps the placed parts seated" in c.reason


def test_selection_orders_choose_the_same_pair_with_different_work(nextage, model):
    task = load_task("rings")
    one = select_step(_setting(task, nextage, model, order=1), 1, "left", rng=np.random.default_rng(3))
    two = select_step(_setting(task, nextage, model, order=2), 1, "left", rng=np.random.default_rng(3))
    a, b = one.chosen, two.chosen
    assert a is not None and b is not None
    assert (a.pose, a.hold_grasp, a.add_grasp) == (b.pose, b.hold_grasp, b.add_grasp)
    # order 1 stops at the first holding grasp with a partner: never more pairs than order 2
    assert one.counts.pairs_tried <= two.counts.pairs_tried


def test_a_later_step_without_a_choice_backs_up_to_another_holding_grasp(nextage, model, monkeypatch):
    import dualasm.planner._select as select

    setting = _setting(load_task("rings"), nextage, model)
    real = select.select_step
    calls = []

    def step(setting, k, arm, **kwargs):
        c = real(setting, k, arm, **kwargs)
        before = kwargs.get("before")
        hold = c.chosen.hold_grasp if k == 1 and c.chosen is not None else before and before.hold_grasp
        calls.append((k, hold, c.status))
        if k == 2 and hold == calls[0][1]:  # step 2 has no choice with the first holding grasp
            return select.StepChoice(status="failed", reason="no pose works (test)", step=2, holding_arm=arm)
        return c

    monkeypatch.setattr(select, "select_step", step)
    chosen = select.select_all(setting, rng=np.random.default_rng(0), arms=("left",))
    assert [c.status for c in chosen] == ["solved", "solved"]
    # step 1 was chosen again, without the holding grasp step 2 could not work with
    assert [k for k, _, _ in calls].count(1) == 2
    first, second = chosen[0].chosen, chosen[1].chosen
    assert first is not None and second is not None
    assert first.hold_grasp != calls[0][1] and second.hold_grasp == first.hold_grasp


def test_a_step_without_a_holding_grasp_names_the_part_in_the_way():
    import numpy as np

    from dualasm.planner._rank import Ranking

    empty = np.zeros(0, dtype=np.int64)
    blocked = Ranking(empty, empty, None, {"post1": 3, "beam0": 0})
    assert blocked.in_the_way("base", 12).startswith("every holding grasp of base is in the way of beam0:")
    split = Ranking(empty, empty, None, {"post1": 3, "beam0": 2})
    text = split.in_the_way("base", 12)
    assert "no holding grasp of base leaves the other hand a way to every later part" in text
    assert "of 12 holding grasps, those that leave a way: post1 3, beam0 2" in text


def test_screening_many_poses_at_once_keeps_what_each_pose_reaches(nextage, model, monkeypatch):
    """`screen_poses` solves every stage batched over the poses and keeps it: each pose it
    returns has a holding configuration that reaches its target and is clear, each assembling
    configuration it kept reaches the seated part's grasp, the poses it drops have none, and
    asking again solves nothing."""
    from dualasm.planner import StepContext
    from dualasm.planner._ikcache import IkCache
    from dualasm.planner._stages import pose_ik, screen_poses

    task = load_task("rings")
    setting = _setting(task, nextage, model)
    ctx = StepContext(setting, 1, "left")
    poses = setting.allowed_poses(1)[:24]
    hold_idx, add_idx = np.arange(0, 60, 3), np.arange(0, 80, 2)
    ik = IkCache(nextage)
    live = screen_poses(ctx, poses, hold_idx, add_idx, ik, np.random.default_rng(0))
    assert 0 < len(live) < len(poses) and np.all(np.isin(live, poses))
    T_asm = setting.ga.assembly.T_world_asm
    for p in poses:
        pik = pose_ik(ctx, int(p), hold_idx, add_idx, ik)
        assert (len(pik.hold_rows) > 0) == (p in live)
        for r in pik.hold_rows:
            T = T_asm[p] @ ctx.hold_grasps.T_part_tcp[hold_idx[r]]
            assert _tcp_error(nextage, pik.q_hold[r][None], "left", T) < 2e-3
        for r in pik.add_rows:
            T = T_asm[p] @ ctx.T_asm_add @ ctx.add_grasps.T_part_tcp[add_idx[r]]
            assert _tcp_error(nextage, pik.q_ins[r][None], "right", T) < 1e-3
    import dualasm.planner._ikcache as cache

    monkeypatch.setattr(cache, "solve_ik", lambda *a, **k: pytest.fail("solved again"))
    assert np.array_equal(screen_poses(ctx, poses, hold_idx, add_idx, ik, np.random.default_rng(1)), live)


def test_a_failed_holding_grasp_rules_out_the_grasps_like_it(nextage, model):
    from scipy.spatial.transform import Rotation

    from dualasm.planner._select import grasps_like

    setting = _setting(load_task("rings"), nextage, model)
    T = setting.grasps["base"].T_part_tcp
    rng = np.random.default_rng(3)
    for g in rng.choice(len(T), 8, replace=False):
        like = grasps_like(setting, int(g))
        assert int(g) in like
        distance = np.linalg.norm(T[:, :3, 3] - T[g, :3, 3], axis=1)
        turn = np.degrees(Rotation.from_matrix(np.swapaxes(T[:, :3, :3], 1, 2) @ T[g, :3, :3]).magnitude())
        expected = np.flatnonzero((distance <= 0.02) & (turn < 30.0))
        assert np.array_equal(like, np.union1d(expected, [g]))
        assert len(like) < len(T)  # grasps elsewhere on the base stay
    alone = _setting(load_task("rings"), nextage, model, backtrack_apart=0.0, backtrack_apart_deg=0.0)
    assert list(grasps_like(alone, 5)) == [5]


def test_blocks_plans_with_denser_grasps_that_hold_the_default_ones(nextage):
    # 24 approach directions hold the default 8: a plan exists; without ruling out the holding
    # grasps beside a failed one, ten near-copies of it used up every backtrack
    from dataclasses import replace

    from dualasm.planner import PlanConfig, plan_task

    task = load_task("blocks")
    config = PlanConfig().for_task(task)
    config = replace(
        config,
        space=replace(config.space, positions=4),
        grasps=replace(config.grasps, approaches=24),
    )
    plan = plan_task(task, nextage, seed=0, config=config)
    assert plan.status == "solved", plan.reason


def test_grasps_refused_alone_leave_the_same_valid_pairs_from_fewer_checked(nextage, monkeypatch):
    # each arm's grasps checked alone before the pairs are made: the same plan, fewer pairs
    from dataclasses import replace

    from dualasm.planner import PlanConfig, _stages, plan_task

    task = load_task("blocks")
    config = PlanConfig().for_task(task)
    config = replace(config, grasps=replace(config.grasps, approaches=16))
    plans = {}
    for name, first in (("whole", 10**12), ("halves", 0)):
        monkeypatch.setattr(_stages, "HALVES_FROM", first)
        plans[name] = plan_task(task, nextage, seed=0, config=config)
    whole, halves = plans["whole"], plans["halves"]
    assert whole.status == halves.status == "solved"
    assert halves.digest() == whole.digest()
    assert halves.stats.counts.pairs_tried < whole.stats.counts.pairs_tried / 2


def test_a_failed_pose_search_met_again_is_not_run_again(nextage, monkeypatch):
    from dualasm.bench import _scale
    from dualasm.planner import PlanConfig, _select, plan_task

    monkeypatch.setattr(_scale, "PLATE_SPACE", {})  # the default positions, where
    task = _scale.synthetic_task("plate", 6)  # step 1 has no pose for both hands: every round fails
    held = PlanConfig(table=False, put_down=False)  # the hands' search alone (not the table, no put-down)
    once = plan_task(task, nextage, seed=0, config=held)
    counter = iter(range(10**6))
    monkeypatch.setattr(_select, "_search_key", lambda *a: str(next(counter)))  # never the same
    every = plan_task(task, nextage, seed=0, config=held)
    assert once.status == every.status == "failed"
    # the second round met the first one's search again and stopped, with the same failure
    assert once.reason.endswith("(a further round would search the same again)")
    assert once.reason.startswith(every.reason.split(" (after")[0])
    c1, c8 = once.stats.counts, every.stats.counts
    assert c1.attempts == 2 and c8.attempts == 8
    assert c8.poses_tried == 8 * c1.poses_tried  # what the skipped rounds would have redone


def test_the_other_arm_at_its_pick_up_is_clear_of_the_holding_arm_at_the_pose():
    """On Baxter the holding arm at an assembly pose over the table can stand where the other
    arm's forearm passes to pick its part up: blocks-baxter (seed 0) chose such pairs and
    failed their approaches in three rounds. Every first-round choice now passes coal's exact
    check with the holder at the pose and the other arm at its pick-up (its gripper, which the
    pick-ups check against the table's parts as boxes, left out)."""
    from dualasm.collision import SphereModel, gripper_links
    from dualasm.robot import Robot

    robot = Robot.load("baxter")
    task = load_task("blocks-baxter")
    model = SphereModel.for_robot(robot)
    ga = GASpace.build(task, robot.arm("left").gripper, space_config=SpaceConfig(**task.space))
    setting = Setting.at_start(task, robot, model, ga, SelectConfig())
    choices = select_all(setting, rng=np.random.default_rng(0).spawn(3)[0])  # the planner's stream
    assert [c.status for c in choices] == ["solved"] * len(task.steps)
    hold_set = setting.ga.grasps[task.base.name].with_flips()
    h = robot.config.table.height
    for choice in choices:
        c = choice.chosen
        holder = choice.holding_arm
        adder = "right" if holder == "left" else "left"
        placed = [p.name for p in task.parts][
            : [p.name for p in task.parts].index(task.steps[choice.step - 1].part)
        ]
        loads = [
            Attachment(
                holder, task.part(n).part, invert(hold_set.T_part_tcp[c.hold_grasp]) @ task.T_asm_part(n)
            )
            for n in placed
        ]
        resting = [
            Obstacle.part(p.part, task.T_world_start(p.name, h)) for p in task.parts if p.name not in placed
        ]
        exact = ExactChecker(robot, model, [Obstacle.table(robot.config.table), *resting], loads)
        q = c.q_assembly.copy()
        cols = robot.arm_columns[adder]
        q[cols] = c.q_pick_add[cols]
        skip = {robot.links[i] for i in gripper_links(robot, adder)}
        Ts = robot.fk(q[None])[0]
        contact = exact.first_contact(Ts)
        assert contact is None or {contact[0], contact[1]} & (skip | {f"{adder} hand"}), (
            choice.step,
            contact,
        )


def _arm_seconds(robot, c, holder: str) -> float:
    """How long the step's straight moves take at the joints' speeds (the slowest joint of
    each): the assembling arm home -> stand-off -> pre-insertion, insertion -> home; the holding
    arm from its stand-off over the base to the assembly pose."""
    adder = "right" if holder == "left" else "left"

    def seconds(a, b, arm):
        cols = robot.arm_columns[arm]
        return float(np.max(np.abs(a[cols] - b[cols]) / robot.velocity[cols]))

    home = robot.home
    total = seconds(c.q_pre_add, home, adder) + seconds(c.q_assembly, c.q_pre_add, adder)
    return total + seconds(c.q_insert, home, adder) + seconds(c.q_assembly, c.q_pre_hold, holder)


def test_comparing_poses_takes_a_pair_no_slower_with_gravity_the_same_way(nextage, model):
    task = load_task("rings")
    first = select_step(
        _setting(task, nextage, model, compare_poses=0), 1, "left", rng=np.random.default_rng(0)
    )
    best = select_step(
        _setting(task, nextage, model, compare_poses=24), 1, "left", rng=np.random.default_rng(0)
    )
    assert first.chosen is not None and best.chosen is not None
    assert best.counts.poses_tried > first.counts.poses_tried
    a, b = _arm_seconds(nextage, first.chosen, "left"), _arm_seconds(nextage, best.chosen, "left")
    assert b <= a + 1e-9, (a, b)
    # the pose compared to puts gravity through the parts as the first one does
    up = [c.T_world_asm[2, :3] for c in (first.chosen, best.chosen)]
    assert np.allclose(up[0], up[1], atol=1e-6)


def _room(robot, c, holder: str) -> float:
    """How far inside its limits the holding arm's nearest joint ends the step [rad]."""
    cols = robot.arm_columns[holder]
    q = c.q_insert[cols]
    return float(np.min(np.minimum(q - robot.lower[cols], robot.upper[cols] - q)))


def test_a_pair_that_leaves_the_holding_arm_room_comes_before_a_sooner_one(nextage, model):
    task = load_task("rings")
    rng = lambda: np.random.default_rng(0)  # noqa: E731
    soonest = select_step(_setting(task, nextage, model, joint_room=0.0), 1, "left", rng=rng())
    assert soonest.chosen is not None
    room = _room(nextage, soonest.chosen, "left") + 0.02  # the soonest pair is cramped by this
    roomy = select_step(_setting(task, nextage, model, joint_room=room), 1, "left", rng=rng())
    assert roomy.chosen is not None
    assert _room(nextage, roomy.chosen, "left") >= room
    a, b = _arm_seconds(nextage, soonest.chosen, "left"), _arm_seconds(nextage, roomy.chosen, "left")
    assert b >= a - 1e-9, (a, b)  # room taken over time
    # where no pair compared has the room, the soonest is taken still
    cramped = select_step(_setting(task, nextage, model, joint_room=10.0), 1, "left", rng=rng())
    assert cramped.chosen is not None and cramped.chosen.pose == soonest.chosen.pose
