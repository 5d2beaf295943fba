"""A pin in a through-hole is free both ways along its axis. A task from CAD keeps both
directions from gravity (``[gravity] cones``): at 90 deg no orientation can, and the task and
the plan say so; at the threshold friction allows, the plan holds the plate so that the pin
rests on the hole's wall, and physics agrees. With the one removal direction of the paper's
model the plan is 'solved' and the pin falls out: the defect this guards against."""

import dataclasses

import numpy as np
import pytest
from cad import pin_through_plate, write_meshes  # tests/ is on sys.path (conftest.py's folder)

from dualasm.cli import main
from dualasm.plan import check_plan
from dualasm.planner import plan_task
from dualasm.precedence import unseatable, with_free_cones
from dualasm.sim import replay
from dualasm.task import load_task


@pytest.fixture(scope="module")
def pin_task(tmp_path_factory):
    """`dualasm init` on a plate with a square through-hole (0.2 mm clearance) and a square pin
    through it, sticking out 1 cm on each side (millimetres)."""
    root = tmp_path_factory.mktemp("through")
    cad = root / "cad"
    write_meshes(cad, pin_through_plate())
    out = root / "pin.toml"
    assert main(["init", str(cad), "--out", str(out), "--directions", "icosphere1", "--trials", "1"]) == 0
    return out


def test_init_keeps_every_free_direction_at_a_threshold_from_friction(pin_task):
    """90 deg for the task; the pin, which no orientation keeps at 90 (free both ways), where
    friction lets it slide, 90 - atan(0.5), + 5."""
    text = pin_task.read_text()
    assert "cones = true" in text
    assert "[gravity]\nthreshold_deg = 90\n" in text
    assert "threshold_deg = 68.4  # free along [0.00, 0.00, 1.00] and [0.00, 0.00, -1.00]" in text
    task = with_free_cones(load_task(pin_task))
    (pin,) = task.seated(1)
    assert pin.part == "pin"
    z = pin.directions[:, 2]
    assert np.isclose(z.max(), 1.0) and np.isclose(z.min(), -1.0)  # out through either face
    assert unseatable(task) == []


def test_at_90_deg_no_orientation_keeps_the_pin_and_the_plan_says_why(pin_task, nextage, capsys):
    text = pin_task.read_text().replace("threshold_deg = 68.4", "threshold_deg = 90", 1)  # the pin's step
    at_90 = pin_task.with_name("pin90.toml")
    at_90.write_text(text)
    assert main(["show", str(at_90)]) == 1
    out = " ".join(capsys.readouterr().out.split())
    assert "pin is free along [0.00, 0.00, 1.00] and [0.00, 0.00, -1.00]" in out
    plan = plan_task(load_task(at_90), nextage, seed=0)
    assert plan.status == "failed"
    assert "no orientation keeps every loose part's free directions more than 90 deg" in plan.reason


def test_the_plan_rests_the_pin_on_the_hole_wall_and_physics_keeps_it(pin_task, nextage):
    plan = plan_task(load_task(pin_task), nextage, seed=0)
    assert plan.status == "solved", plan.reason
    assert check_plan(plan).ok
    report, _ = replay(plan)
    assert [s.status for s in report.seats] == ["seated"], report.summary()


def test_with_one_removal_direction_the_plan_drops_the_pin(pin_task, nextage):
    """The paper's model (one direction, +z, at 90 deg) lets the plan hold the plate level: the
    pin then falls through its hole as the hand lets go, and physics says so."""
    task = load_task(pin_task)
    one_way = dataclasses.replace(
        task, cones=False, steps=tuple(dataclasses.replace(s, threshold_deg=90.0) for s in task.steps)
    )
    plan = plan_task(one_way, nextage, seed=0)
    assert plan.status == "solved", plan.reason
    report, _ = replay(plan)
    assert report.verdict == "failed" and report.seats[0].status == "left"


def test_the_graph_init_made_gives_the_cones_the_task_itself_gives(pin_task):
    """`init` works the free cones out from the graph of the meshes as read (file order,
    product frame), reordered to the task's parts: the same cones as the task's own graph."""
    from dualasm.precedence import blocking_graph, read_product, task_product

    product = read_product([pin_task.parent / "cad"], None)
    graph = blocking_graph(product, sphere="icosphere1")
    task = load_task(pin_task)
    names = list(product.names)  # the file stems, here the parts' names
    order = [names.index(p.name) for p in task.parts]
    ours = with_free_cones(task, graph=graph.reordered(order, [p.name for p in task.parts]))
    own = with_free_cones(task, graph=blocking_graph(task_product(task), sphere="icosphere1"))
    for a, b in zip(ours.seated(1), own.seated(1), strict=True):
        assert a.part == b.part
        assert {tuple(np.round(d, 6)) for d in a.directions} == {tuple(np.round(d, 6)) for d in b.directions}
