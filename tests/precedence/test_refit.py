"""Convex pieces fitted to their mates for the physics model: a plate whose one piece is its
convex hull fills its through-hole, where the pin sits; fitted, the plate's pieces clear the pin
by the clearance (coal as the judge), stay convex, keep the plate's volume, and the pin's seat
is judged in physics (the plate level, it drops through the hole)."""

import dataclasses

import numpy as np
import pytest
from cad import pin_through_plate  # tests/ is on sys.path (conftest.py's folder)

from dualasm.precedence import fitted_pieces, piece_overlaps
from dualasm.precedence._refit import CLEARANCE_M
from dualasm.task import Task, load_task


@pytest.fixture(scope="module")
def hull_task(tmp_path_factory) -> Task:
    """The plate (its one piece: its hull, filling the hole) and the pin through it, as a task."""
    root = tmp_path_factory.mktemp("refit")
    meshes = pin_through_plate(pin_centre=(0.0, 0.0, 0.0))  # the pin away from the hole
    for name, mesh in meshes.items():
        mesh.export(root / f"{name}.stl")
    (root / "t.toml").write_text(
        """name = "t"
[[parts]]
name = "plate"
mesh = "plate.stl"
start = { xyz = [0.33, 0.16, 0.02], rpy_deg = [0, 0, 0] }
[[parts]]
name = "pin"
mesh = "pin.stl"
start = { xyz = [0.30, -0.18, 0.02], rpy_deg = [90, 0, 0] }
[[steps]]
part = "pin"
pose = { xyz = [0.03, 0.0, -0.01] }
removal = [0.0, 0.0, 1.0]
insert_distance = 0.04
"""
    )
    task = load_task(root / "t.toml")
    hull = dataclasses.replace(task.part("plate").part, pieces=(meshes["plate"].convex_hull,))
    parts = tuple(dataclasses.replace(p, part=hull) if p.name == "plate" else p for p in task.parts)
    return dataclasses.replace(task, parts=parts)


def _placed(task, name, pieces):
    out = []
    for q in pieces[name]:
        m = q.copy()
        m.apply_transform(task.T_asm_part(name))
        out.append(m)
    return out


def test_the_hull_fills_the_hole_and_the_fitted_pieces_clear_the_pin(hull_task):
    import coal

    raw = piece_overlaps(hull_task, [("plate", "pin")])
    assert max(o.depth for o in raw) > 5e-3  # the hull reaches 6 mm into the pin
    fitted = fitted_pieces(hull_task)
    assert max(o.depth for o in piece_overlaps(hull_task, [("plate", "pin")], fitted)) == 0.0
    plate = hull_task.part("plate").part
    assert all(q.is_convex for q in fitted["plate"])
    volume = sum(q.volume for q in fitted["plate"])
    assert 0.97 * plate.mesh.volume < volume < 1.001 * plate.mesh.volume  # the hole gone, the rest kept

    def convex(m):
        points = coal.StdVec_Vec3s()
        points.extend(list(np.asarray(m.vertices, dtype=float)))
        return coal.Convex.convexHull(points, False, None)

    identity = coal.Transform3s()
    gaps = [
        coal.distance(convex(a), identity, convex(b), identity, coal.DistanceRequest(), coal.DistanceResult())
        for a in _placed(hull_task, "plate", fitted)
        for b in _placed(hull_task, "pin", fitted)
    ]
    assert min(gaps) > 0.9 * CLEARANCE_M


def test_the_fitted_pin_falls_through_its_hole_in_physics(hull_task):
    """The plate level, gravity down the hole: with the hull filling it the seat could not be
    judged (the pin would be pushed out of the hull, or wedged in it); with fitted pieces the
    pin drops through at once, as it would."""
    from dualasm.sim import ProbeConfig, probe_task

    (result,) = probe_task(hull_task, ProbeConfig(axes=1))
    assert "leaves its seat before gravity turns" in result.note, result


def test_fitted_pieces_are_kept_in_the_cache_by_what_they_depend_on(hull_task, monkeypatch, tmp_path):
    from dualasm.precedence import _refit

    monkeypatch.setenv("DUALASM_CACHE", str(tmp_path))
    fresh = fitted_pieces(hull_task, use_cache=False)
    first = fitted_pieces(hull_task)
    assert len(list(tmp_path.glob("fitted-*.npz"))) == 1
    calls = []
    monkeypatch.setattr(_refit, "_fitted", lambda *a: calls.append(a) or fresh)
    again = fitted_pieces(hull_task)
    assert not calls  # read back, not fitted
    for pieces in (first, again):
        assert list(pieces) == list(fresh)
        for name in fresh:
            assert len(pieces[name]) == len(fresh[name])
            for a, b in zip(pieces[name], fresh[name], strict=True):
                assert np.array_equal(a.vertices, b.vertices) and np.array_equal(a.faces, b.faces)
    # the pin seated 1 mm lower: other pieces, fitted again
    step = dataclasses.replace(hull_task.steps[0], T_asm_part=hull_task.steps[0].T_asm_part.copy())
    step.T_asm_part[2, 3] -= 1e-3
    fitted_pieces(dataclasses.replace(hull_task, steps=(step,)))
    assert len(calls) == 1 and len(list(tmp_path.glob("fitted-*.npz"))) == 2
