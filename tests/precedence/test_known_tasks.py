"""On the assembled meshes of the built-in tasks, the blocking graph frees each part along the
removal direction its hand-written task gives, and the inferred removal is that direction."""

import numpy as np
import pytest

from dualasm.precedence import blocking_graph, task_product
from dualasm.precedence._order import removal_direction
from dualasm.task import load_task


@pytest.mark.parametrize("name", ["rings", "blocks", "wheel", "bearing", "peg"])
def test_inferred_removals_match_the_hand_written_ones(name):
    task = load_task(name)
    product = task_product(task)
    graph = blocking_graph(product, "icosphere1")
    for step in task.steps:
        before = [product.index(p.name) for p in task.parts[: step.index]]
        free = graph.free(product.index(step.part), before)
        assert free.any(), step.part
        assert np.allclose(removal_direction(graph.directions, free), step.removal, atol=1e-6), step.part
