"""The built-in Fabrica tasks, made by `dualasm init` from the shipped meshes: they load (so
`dualasm show` accepts them) with their convex pieces given, and their removal directions are
what a person sees in the product."""

import numpy as np
import pytest

from dualasm.parts import _mesh
from dualasm.task import load_task

Z, Y = np.array([0.0, 0.0, 1.0]), np.array([0.0, 1.0, 0.0])


def angle_deg(a, b) -> float:
    return float(np.degrees(np.arccos(np.clip(np.dot(a, b) / np.linalg.norm(a) / np.linalg.norm(b), -1, 1))))


def removals(name: str, monkeypatch) -> dict:
    monkeypatch.setattr(_mesh, "_coacd", lambda m, t: pytest.fail(f"{name}: decomposed although pieces ship"))
    task = load_task(name)
    assert all(p.pieces_file is not None for p in task.parts)
    return task, {s.part: s.removal for s in task.steps}


def test_beam_posts_and_cross_beams_go_on_from_above(monkeypatch):
    task, r = removals("fabrica-beam", monkeypatch)
    assert task.base.name == "part6"  # the base beam with the two mortises
    for part in ("part2", "part3", "part0", "part1"):  # posts into mortises, beams onto the posts
        assert angle_deg(r[part], Z) < 1e-6, part


def test_car_wheels_slide_off_their_axles_outwards(monkeypatch):
    task, r = removals("fabrica-car", monkeypatch)
    assert task.base.name == "part1"  # the chassis: every other part touches it
    centre = task.part("part1").part.mesh.bounds.mean(axis=0)
    for wheel in ("part0", "part3", "part4", "part5"):
        d = r[wheel]
        assert min(angle_deg(d, Y), angle_deg(d, -Y)) < 1.0, wheel  # along the axle, ±y
        out = task.T_asm_part(wheel)[:3, 3] + task.part(wheel).part.mesh.bounds.mean(axis=0) - centre
        assert np.dot(d, out) > 0, wheel  # away from the chassis
    assert min(angle_deg(r["part2"], Z), angle_deg(r["part2"], -Z)) < 1e-6  # the body: vertically


def test_plumbers_block_cap_and_bolts_from_above_insert_along_its_slot(monkeypatch):
    task, r = removals("fabrica-plumbers-block", monkeypatch)
    assert task.base.name == "part2"
    for part in ("part3", "part1", "part4"):  # the cap onto the insert, the bolts down through it
        assert angle_deg(r[part], Z) < 1e-6, part
    assert min(angle_deg(r["part0"], Y), angle_deg(r["part0"], -Y)) < 1e-6  # the insert slides in along y


def test_gamepad_buttons_and_sticks_from_above_bar_along_its_slot(monkeypatch):
    task, r = removals("fabrica-gamepad", monkeypatch)
    assert task.base.name == "part3"  # the body
    for part in ("part0", "part1", "part2", "part5"):
        assert angle_deg(r[part], Z) < 1e-6, part
    assert min(angle_deg(r["part4"], Y), angle_deg(r["part4"], -Y)) < 1e-6
