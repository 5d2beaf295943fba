"""The task file `init` writes keeps the parts where the CAD put them: the assembled poses and
removal directions to 0.1 µm, so that parts that only touch in the CAD still only touch."""

import tomllib
from pathlib import Path

import numpy as np

import dualasm
from dualasm.authoring import TaskHeader, part_names, task_text
from dualasm.precedence import assembly_orders, blocking_graph, read_product

BEAM = Path(dualasm.__file__).parent / "data" / "fabrica" / "beam"


def test_assembled_poses_are_written_as_the_meshes_give_them():
    product = read_product([BEAM], "cm")
    graph = blocking_graph(product)
    order = assembly_orders(product, graph, limit=1)[0]
    data = tomllib.loads(task_text(product, graph, order, TaskHeader("beam", "beam_meshes")).text)
    centres = {n: m.bounds.mean(axis=0) for n, m in zip(part_names(product), product.meshes, strict=True)}
    base = data["parts"][0]["name"]
    for step in data["steps"]:
        offset = centres[step["part"]] - centres[base]
        assert np.abs(np.array(step["pose"]["xyz"]) - offset).max() <= 5e-8, step["part"]
        removal = np.array(step["removal"])
        assert abs(np.linalg.norm(removal) - 1.0) <= 1e-6, step["part"]
