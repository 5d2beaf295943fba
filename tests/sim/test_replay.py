"""The physics replay: the weld holds a part where the plan says, handles move continuously,
seats are measured relative to the base, and the gravity constraint is what keeps parts on
their seats (the negative controls: the same tasks planned without it lose parts)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from dualasm.geometry import make_pose
from dualasm.planner import PlanConfig, plan_task
from dualasm.sim import build_world, interpolate_poses, replay, seat_errors
from dualasm.task import load_task


@pytest.fixture(scope="module")
def plans(nextage):
    """rings and blocks (seed 0), each planned with and without the gravity constraint."""
    out = {}
    for name in ("rings", "blocks"):
        task = load_task(name)
        for gravity in (True, False):
            plan = plan_task(task, nextage, seed=0, config=PlanConfig(gravity=gravity))
            assert plan.status == "solved", plan.reason
            out[name, gravity] = plan
    return out


def test_a_closed_hand_holds_its_part_at_the_planned_grip(nextage):
    task = load_task("rings")
    world = build_world(task, nextage.config.table)
    R = Rotation.from_euler("xyz", [0.4, -0.3, 1.1]).as_matrix()
    T_world_tcp = make_pose(R, np.array([0.3, 0.1, 0.15]))
    T_tcp_part = make_pose(
        Rotation.from_euler("xyz", [0.2, 0.0, -0.5]).as_matrix(), np.array([0.01, 0, 0.03])
    )
    world.set_handle("left", T_world_tcp[:3, 3], np.roll(Rotation.from_matrix(R).as_quat(), 1))
    world.hold("left", "base", T_tcp_part)
    for _ in range(1500):  # 3 s under gravity, lifted off the table
        world.mj.mj_step(world.model, world.data)
    T = world.part_poses()["base"]
    expected = T_world_tcp @ T_tcp_part
    assert np.linalg.norm(T[:3, 3] - expected[:3, 3]) < 1e-3  # the weld sags under 1 mm
    assert np.allclose(T[:3, :3], expected[:3, :3], atol=1e-2)
    world.hold("left", "base", None)
    for _ in range(500):  # released: it falls
        world.mj.mj_step(world.model, world.data)
    assert world.part_poses()["base"][2, 3] < expected[2, 3] - 0.05


def test_a_part_waiting_on_the_table_rests_out_of_its_contact_until_its_hand_takes_it(plans):
    """A part not yet taken is held where it starts and does not touch the table (it still
    touches parts); the replay lets it go when a hand closes on it. rings: ring2 waits for
    the whole first step."""
    from dualasm.sim import ReplayConfig
    from dualasm.sim._replay import _Replay

    plan = plans["rings", True]
    run = _Replay(plan, ReplayConfig())
    world, m, d = run.world, run.model, run.data
    start = plan.task.T_world_start("ring2", plan.robot.config.table.height)
    first = next(
        j for j, s in enumerate(plan.segments) if any("ring2" in g for g in plan.gripped(s).values())
    )
    taken = int(np.flatnonzero(run.seg_of == first)[0])  # the physics step that enters that segment
    table = m.geom("table").id
    ring2 = set(world.geoms["ring2"].tolist())

    def touching_table(body_geoms):
        return any(
            {int(c.geom1), int(c.geom2)} & body_geoms and table in (c.geom1, c.geom2)
            for c in d.contact[: d.ncon]
        )

    for k in range(taken):
        run.step(k)
        assert not touching_table(ring2), k
    assert np.linalg.norm(world.part_poses()["ring2"][:3, 3] - start[:3, 3]) < 2e-4  # where it started
    assert "ring2" in run.resting
    run.step(taken)
    assert "ring2" not in run.resting and not d.eq_active[world.rest_weld["ring2"]]
    assert set(m.geom_conaffinity[world.geoms["ring2"]].tolist()) == set(
        m.geom_conaffinity[world.geoms["base"]].tolist()
    )
    assert not run.resting  # ring2 is the last part taken


def test_handles_pass_through_every_waypoint_and_move_between_them():
    rng = np.random.default_rng(0)
    T = np.stack(
        [make_pose(Rotation.random(random_state=k).as_matrix(), rng.normal(size=3)) for k in range(4)]
    )
    t_way = np.array([0.0, 1.0, 1.0, 3.0])  # a repeated time: the later waypoint holds from then on
    pos, quat = interpolate_poses(t_way, T, np.array([0.0, 0.5, 1.0, 2.0, 3.0]))
    assert np.allclose(pos[[0, 2, 4]], T[[0, 2, 3], :3, 3])
    assert np.allclose(pos[1], (T[0, :3, 3] + T[1, :3, 3]) / 2)
    assert np.allclose(pos[3], (T[2, :3, 3] + T[3, :3, 3]) / 2)
    R = Rotation.from_quat(np.roll(quat, -1, axis=1)).as_matrix()
    assert np.allclose(R[[0, 2, 4]], T[[0, 2, 3], :3, :3], atol=1e-9)
    assert np.allclose(np.linalg.norm(quat, axis=1), 1.0)


def test_seat_errors_are_relative_to_the_base_and_blind_to_a_turn_about_the_removal_axis():
    base = make_pose(Rotation.from_euler("z", 0.7).as_matrix(), np.array([0.2, 0.1, 0.3]))
    seat = make_pose(Rotation.from_euler("y", 0.3).as_matrix(), np.array([0.0, 0.0, 0.05]))
    com, axis = np.array([[0.0, 0.0, 0.01]]), np.array([[0.0, 0.0, 1.0]])  # removal along the base's z
    on_seat = base @ seat
    drift, angle = seat_errors(base, on_seat[None], seat[None], com, axis)
    assert drift[0] < 1e-12 and angle[0] < 1e-4

    spun = base @ make_pose(Rotation.from_rotvec([0, 0, 0.9]).as_matrix(), np.zeros(3)) @ seat
    tilted = base @ make_pose(Rotation.from_rotvec([np.radians(30), 0, 0]).as_matrix(), np.zeros(3)) @ seat
    moved = base @ make_pose(np.eye(3), np.array([0.003, 0.0, 0.0])) @ seat
    k = 3
    drift, angle = seat_errors(
        base,
        np.stack([spun, tilted, moved]),
        np.stack([seat] * k),
        np.vstack([com] * k),
        np.vstack([axis] * k),
    )
    assert angle[0] < 1e-4  # a turn about the removal axis: still seated
    assert np.isclose(angle[1], 30.0)
    assert np.isclose(drift[2], 0.003) and angle[2] < 1e-4


@pytest.mark.parametrize("name", ["rings", "blocks"])
def test_the_gravity_constraint_keeps_parts_seated_and_without_it_they_fall(plans, name):
    kept, _ = replay(plans[name, True])
    assert kept.verdict == "passed", [(s.part, s.worst_mm) for s in kept.seats]
    assert all(s.worst_mm < 5.0 and s.final_mm < 5.0 for s in kept.seats)
    lost, _ = replay(plans[name, False])
    assert lost.verdict == "failed"
    fallen = [s for s in lost.seats if s.status == "left"]
    assert fallen and all(s.worst_mm > 50.0 for s in fallen)  # fallen off, not nudged
    first = lost.first_failure
    assert first is not None and first.left is not None
    assert first.left.segment.startswith(f"step{first.left.step}/")
    assert not first.asap_stable


@pytest.fixture(scope="module")
def beam_plan(nextage):
    plan = plan_task(load_task("fabrica-beam"), nextage, seed=0)
    assert plan.status == "solved", plan.reason
    return plan


def test_fitted_pieces_let_every_fabrica_seat_be_judged(beam_plan):
    """The base's own pieces fill part of its mortises (up to 3 mm into the posts); fitted to
    the mates, every seat is judged, and kept."""
    report, frames = replay(beam_plan, frame_every_s=5.0)
    assert [s.status for s in report.seats] == ["seated"] * 4, report.summary()
    assert all(s.overlap_mm == 0.0 for s in report.seats)
    assert len(frames) >= beam_plan.segments[-1].t[-1] / 5.0
    assert set(frames[-1].parts) == {p.name for p in beam_plan.task.parts}


def test_a_seat_the_pieces_cannot_show_is_unverifiable_not_failed(beam_plan, monkeypatch):
    """Where fitting leaves pieces that overlap a mate (here: not fitted at all), the seat is
    kept on its seat and reported unverifiable, not judged."""
    import dualasm.sim._model as model
    import dualasm.sim._replay as replay_module

    def own(task):
        return {p.name: list(p.part.pieces) for p in task.parts}

    monkeypatch.setattr(model, "physics_pieces", own)
    monkeypatch.setattr(replay_module, "physics_pieces", own)
    report, _ = replay(beam_plan)
    deep = [s for s in report.seats if s.overlap_mm > 0.5]
    assert deep and all(s.status == "unverifiable" for s in deep)
    assert report.passed and report.verdict in ("unverifiable", "passed")
    assert all(s.worst_mm < 5.0 for s in deep)  # kept on their seats, mates of the others


def test_a_clear_replay_at_the_first_step_stands_and_agrees_with_the_fine_step(plans):
    from dualasm.sim import ReplayConfig

    quick, _ = replay(plans["rings", True])
    assert quick.settings["timestep_s"] == ReplayConfig().first_timestep > ReplayConfig().physics.timestep
    assert "first_timestep_s" not in quick.settings  # judged once: every seat well within tolerance
    fine, _ = replay(plans["rings", True], ReplayConfig(first_timestep=0.0))
    assert fine.settings["timestep_s"] == ReplayConfig().physics.timestep
    assert quick.verdict == fine.verdict == "passed"
    for a, b in zip(quick.seats, fine.seats, strict=True):
        assert abs(a.worst_mm - b.worst_mm) < 1.0 and abs(a.worst_deg - b.worst_deg) < 2.0


def test_a_seat_lost_at_the_first_step_is_judged_again_at_the_fine_step(plans):
    from dualasm.sim import ReplayConfig

    lost, _ = replay(plans["rings", False])
    assert lost.verdict == "failed"
    assert lost.settings["timestep_s"] == ReplayConfig().physics.timestep  # the fine step's verdict
    assert lost.settings["first_timestep_s"] == ReplayConfig().first_timestep


def test_a_seat_near_its_tolerance_is_not_clear():
    from dualasm.sim._replay import Seat, VerifyReport

    def report(worst_mm, worst_deg, final_mm, status="seated"):
        seat = Seat("p", 1, status=status, worst_mm=worst_mm, worst_deg=worst_deg, final_mm=final_mm)
        return VerifyReport("t", 0, [seat], {"tolerance_mm": 5.0, "tolerance_deg": 10.0})

    assert report(1.0, 1.0, 0.5).clear(0.5)
    assert not report(3.0, 1.0, 0.5).clear(0.5)  # past half the drift allowed
    assert not report(1.0, 6.0, 0.5).clear(0.5)  # past half the tilt allowed
    assert not report(1.0, 1.0, 1.8).clear(0.5)  # ASAP's 2 mm could go either way
    assert not report(1.0, 1.0, float("nan")).clear(0.5)
    assert report(9.0, 1.0, 0.5, status="unverifiable").clear(0.5)  # not judged: no say
