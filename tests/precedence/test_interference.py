"""Interference in CAD made in the test: a peg drawn 0.2 mm wider than its hole on every side (a
press fit) is contact, said, and planned; a block sunk 5 mm into another is a collision, refused
at once naming the pair, the depth and where; a block in an open-ended channel slides out along
the channel's flush faces as well as up."""

import time

import numpy as np
import pytest
import trimesh
from cad import box, write_meshes  # tests/ is on sys.path (conftest.py's folder)

from dualasm.cli import main
from dualasm.parts import check_fit, interference
from dualasm.precedence import blocking_graph, read_product
from dualasm.task import load_task


def _plate_with_hole(hole: float):
    return trimesh.boolean.difference(
        [box((0.12, 0.08, 0.02), (0, 0, -0.01)), box((hole, hole, 0.016), (0.03, 0, -0.006))],
        engine="manifold",
    )


def test_the_depth_of_a_press_fit_is_measured():
    found = interference(_plate_with_hole(0.012), box((0.0124, 0.0124, 0.04), (0.03, 0, 0.006)))
    assert found is not None and found.kind == "press fit"
    assert found.depth == pytest.approx(0.0002 * np.sqrt(2), abs=1e-5)  # the peg's edges in the corners
    assert found.volume == pytest.approx(4 * 0.0122 * 0.0002 * 0.014, rel=0.1)  # the walls' shell
    assert interference(box((0.01, 0.01, 0.01), (0, 0, 0)), box((0.01, 0.01, 0.01), (0.01, 0, 0))) is None


def test_a_press_fit_is_contact_and_plans(tmp_path, capsys, nextage):
    cad = tmp_path / "cad"
    write_meshes(
        cad, {"plate": _plate_with_hole(0.012), "peg": box((0.0124, 0.0124, 0.04), (0.03, 0, 0.006))}
    )
    out = tmp_path / "fit.toml"
    assert main(["init", str(cad), "--out", str(out), "--directions", "icosphere1", "--trials", "1"]) == 0
    err = " ".join(capsys.readouterr().err.split())
    assert "interference: peg and plate reach 0.28 mm into each other" in err
    assert "press fit or tessellation): taken as contact" in err
    task = load_task(out)  # the loader takes the press fit too
    (step,) = task.steps
    assert np.allclose(step.removal, [0, 0, 1], atol=1e-6)
    from dualasm.planner import plan_task

    plan = plan_task(task, nextage, seed=0)
    assert plan.status == "solved", plan.reason


def test_a_real_collision_is_refused_at_once_naming_the_pair(tmp_path, capsys):
    cad = tmp_path / "cad"
    write_meshes(cad, {"a": box((0.04, 0.04, 0.02), (0, 0, 0)), "b": box((0.02, 0.02, 0.02), (0, 0, 0.015))})
    started = time.perf_counter()
    assert main(["init", str(cad), "--out", str(tmp_path / "t.toml"), "--units", "mm"]) == 2
    assert time.perf_counter() - started < 60.0  # a generous bound: refused before any slow work
    err = " ".join(capsys.readouterr().err.split())
    assert "parts 'a' and 'b' collide: one reaches 5.00 mm into the other" in err
    assert not (tmp_path / "t.toml").exists()
    a, b = box((0.04, 0.04, 0.02), (0, 0, 0)), box((0.02, 0.02, 0.02), (0, 0, 0.015))
    with pytest.raises(Exception, match="collide"):
        check_fit(["a", "b"], [a, b], "x")


def test_a_block_slides_out_of_an_open_channel_along_its_flush_faces():
    channel = trimesh.boolean.difference(
        [box((0.06, 0.05, 0.02), (0, 0, 0)), box((0.07, 0.02, 0.012), (0, 0, 0.005))], engine="manifold"
    )  # a slot 20 mm wide along x, open at both ends and on top
    block = box((0.03, 0.02, 0.012), (0, 0, 0.005))  # flush with both walls and the floor

    class P:  # a product in the test's own words
        names = ("channel", "block")
        meshes = (channel, block)

    import dualasm.precedence._product as product_module

    product = product_module.Product(P.names, P.meshes, (), "m")
    graph = blocking_graph(product, sphere="icosphere1", use_cache=False)
    free = graph.directions[graph.free(1, [0, 1])]
    along = lambda v: bool(np.any(np.all(np.isclose(free, v, atol=1e-6), axis=1)))  # noqa: E731
    assert along([0, 0, 1]) and along([1, 0, 0]) and along([-1, 0, 0])
    assert not along([0, 1, 0]) and not along([0, 0, -1])
    assert np.all(free[:, 2] > -1e-6) and np.all(np.abs(free[:, 1]) < 1e-6)  # up, or along the slot


def test_read_product_notes_nothing_for_parts_that_only_touch(tmp_path):
    cad = tmp_path / "cad"
    write_meshes(cad, {"plate": _plate_with_hole(0.0124), "peg": box((0.012, 0.012, 0.04), (0.03, 0, 0.006))})
    product = read_product([cad])
    assert not any("interference" in n for n in product.notes)


def test_a_pair_is_measured_once_where_it_is(monkeypatch):
    """The same two shapes at the same place are measured once per process; moved by a
    micrometre, anew."""
    from dualasm.parts import _interference

    calls = []
    real = _interference._measure
    monkeypatch.setattr(_interference, "_measure", lambda *a: calls.append(1) or real(*a))
    monkeypatch.setattr(_interference, "_measured", _interference.Memo(8))
    plate, peg = _plate_with_hole(0.012), box((0.0124, 0.0124, 0.04), (0.03, 0, 0.006))
    first = interference(plate, peg)
    assert interference(plate.copy(), peg.copy()) == first and len(calls) == 1
    moved = peg.copy()
    moved.apply_translation([1e-6, 0.0, 0.0])
    assert interference(plate, moved) is not None and len(calls) == 2


def test_a_task_read_again_keeps_its_parts(tmp_path, monkeypatch):
    """A command reloads the task file it wrote: each part (its resting faces found once) is
    the one read before, unless its file changed."""
    cad = tmp_path / "cad"
    write_meshes(
        cad, {"plate": _plate_with_hole(0.012), "peg": box((0.0124, 0.0124, 0.04), (0.03, 0, 0.006))}
    )
    out = tmp_path / "fit.toml"
    from dualasm.cli import main as run

    assert run(["init", str(cad), "--out", str(out), "--directions", "icosphere1", "--trials", "0"]) == 0
    first, again = load_task(out), load_task(out)
    assert all(a.part is b.part for a, b in zip(first.parts, again.parts, strict=True))
    peg_file = next(p.part.source for p in first.parts if p.name == "peg")
    mesh = trimesh.load(peg_file)
    mesh.apply_translation([0.0, 0.0, 1e-6])
    mesh.export(peg_file)
    changed = load_task(out)
    assert changed.part("peg").part is not first.part("peg").part
    assert changed.part("plate").part is first.part("plate").part


def test_planning_an_inited_task_finds_the_graph_init_made(tmp_path, monkeypatch):
    from dualasm.precedence import _blocking, with_free_cones

    monkeypatch.setenv("DUALASM_CACHE", str(tmp_path / "cache"))
    cad = tmp_path / "cad"
    write_meshes(
        cad, {"plate": _plate_with_hole(0.012), "peg": box((0.0124, 0.0124, 0.04), (0.03, 0, 0.006))}
    )
    out = tmp_path / "fit.toml"
    assert main(["init", str(cad), "--out", str(out), "--trials", "0"]) == 0
    monkeypatch.setattr(_blocking, "_compute", lambda *a: pytest.fail("the graph swept again"))
    task = with_free_cones(load_task(out))  # what plan does with a task from init
    assert any(len(s.directions) for k in range(1, len(task.steps) + 1) for s in task.seated(k))
