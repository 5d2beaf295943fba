"""Orders onto one base, ranked by how well gravity can keep every placed part seated; other
orders of a task; `init --base`, `plan --orders`."""

import numpy as np
import pytest

from dualasm.cli import main
from dualasm.geometry import directions
from dualasm.precedence import (
    AssemblyOrder,
    OrderStep,
    Product,
    assembly_orders,
    blocking_graph,
    gravity_margin,
    other_orders,
    read_product,
)
from dualasm.precedence._order import GRAVITY_SPHERE
from dualasm.task import load_task


def order_of(*removals) -> AssemblyOrder:
    steps = tuple(
        OrderStep(k + 1, np.asarray(d, float), np.zeros((0, 3)), 0.0) for k, d in enumerate(removals)
    )
    return AssemblyOrder(0, steps)


@pytest.mark.parametrize(
    ("removals", "threshold", "margin"),
    [
        ([[0, 0, 1]], 90.0, 90.0),  # gravity straight down the removal's opposite: 180 deg
        ([[0, 0, 1], [0, 0, -1]], 90.0, 0.0),  # opposite removals: gravity sideways, on the threshold
        ([[0, 0, 1], [0, 0, -1]], 100.0, -10.0),  # no orientation keeps both
        ([[1, 0, 0], [0, 1, 0], [0, 0, 1]], 90.0, np.degrees(np.arccos(-1 / np.sqrt(3))) - 90),
    ],
)
def test_the_gravity_margin_of_an_order_is_that_of_its_hardest_prefix(removals, threshold, margin):
    g = directions(GRAVITY_SPHERE)
    got = gravity_margin(order_of(*removals), g, threshold)
    assert margin - 6.0 <= got <= margin + 1e-9  # sampled gravity: a lower bound, about 8 deg apart
    # a prefix is never harder than the whole order
    assert gravity_margin(order_of(*removals[:1]), g, threshold) >= gravity_margin(
        order_of(*removals), g, threshold
    )


@pytest.fixture
def product(tmp_path, write_product) -> Product:
    folder = tmp_path / "parts"
    write_product(folder, 1.0)
    return read_product([folder], "m")


def test_orders_onto_a_base_are_distinct_and_ranked(product):
    graph = blocking_graph(product, "icosphere1")
    plate = product.index("plate")
    orders = assembly_orders(product, graph, base=plate, limit=5)
    block, peg = product.index("block"), product.index("peg")
    assert sorted(o.parts for o in orders) == sorted([[plate, block, peg], [plate, peg, block]])
    margins = [o.gravity_margin_deg for o in orders]
    assert margins == sorted(margins, reverse=True)
    onto_peg = assembly_orders(product, graph, base=product.index("peg"), limit=5)
    assert all(o.parts[0] == product.index("peg") for o in onto_peg)
    plate_step = next(s for s in onto_peg[0].steps if s.part == plate)
    assert np.allclose(plate_step.removal, [0, 0, -1], atol=1e-6)  # the plate comes off the peg downwards


def test_a_tasks_other_orders_keep_its_parts_poses_and_base():
    task = load_task("blocks")
    others = other_orders(task, 3)
    assert others, "blocks has more than one order"
    own = [p.name for p in task.parts]
    for other in others:
        names = [p.name for p in other.parts]
        assert names != own and names[0] == own[0] and sorted(names) == sorted(own)
        assert [s.part for s in other.steps] == names[1:]
        for s in other.steps:
            assert np.allclose(s.T_asm_part, task.T_asm_part(s.part))
            assert np.isclose(np.linalg.norm(s.removal), 1.0)


def test_init_takes_the_base_it_is_given(tmp_path, capsys, write_product):
    write_product(tmp_path / "cad", 1000.0)
    out = tmp_path / "onto_peg.toml"
    args = ["init", str(tmp_path / "cad"), "--out", str(out), "--directions", "icosphere1", "--trials", "0"]
    # onto the peg, the plate leaves it downwards and the block upwards: gravity cannot keep both
    assert main([*args, "--base", "peg"]) == 1
    assert "it cannot plan as it is" in capsys.readouterr().out
    task = load_task(out)  # written all the same, for the user to edit
    assert task.parts[0].name == "peg"
    assert "the base is peg" in out.read_text()
    assert main([*args, "--base", "pge", "--force"]) == 2
    assert "--base pge: no such part; did you mean 'peg'" in capsys.readouterr().err


def test_plan_tries_other_orders_when_the_first_fails(tmp_path, capsys):
    out = tmp_path / "bundle"
    # rings' parts leave along +z and +x: no orientation keeps gravity 179 deg from both
    assert main(["plan", "rings", "--out", str(out), "--threshold-deg", "179", "--orders", "3"]) == 1
    err = " ".join(capsys.readouterr().err.split())
    assert "order 1 of up to 3 (as the task gives it): failed" in err
    assert "order 2: base -> ring2 -> ring1: failed" in err
    assert "no other order planned; the bundle holds the task's own order" in err
    assert (out / "plan.json").is_file()
