"""Other orders for a task: its parts at their assembled poses read as a product, the orders
onto the same base ranked as for meshes, each one written as a task (the same parts, starts
and poses; the removal directions and insertions inferred for the new order)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

from ..errors import DualasmError
from ..task import Seated, Step, Task
from ._blocking import SEAT_SLACK_M, BlockingGraph, blocking_graph
from ._order import AssemblyOrder, assembly_orders
from ._product import Product

#: An insertion starts this far [m] beyond the depth a part reaches into its mates, and is
#: never shorter than :data:`MIN_INSERT`.
INSERT_MARGIN = 0.01
MIN_INSERT = 0.02


def insert_distance(depth: float) -> float:
    """The insertion length [m] for a part reaching ``depth`` [m] into its mates."""
    return max(depth + INSERT_MARGIN, MIN_INSERT)


def task_product(task: Task) -> Product:
    """The task's parts at their assembled poses, in the assembly frame, as a product."""
    meshes = []
    for p in task.parts:
        mesh = p.part.mesh.copy()
        mesh.apply_transform(task.T_asm_part(p.name))
        meshes.append(mesh)
    files = tuple(p.mesh_file or Path(f"{p.name}.builder") for p in task.parts)
    return Product(tuple(p.name for p in task.parts), tuple(meshes), files, "m")


def with_inferred_removals(task: Task, *, graph: BlockingGraph | None = None) -> Task:
    """``task`` with the removal directions its file left out worked out from its meshes at
    their assembled poses (as ``dualasm init`` does): the free axis farthest from every blocked
    direction past the parts before it, and, when its insertion length is left out too, as long
    as the part reaches into its mates plus a margin. Given values are kept."""
    from ._order import order_step

    product = task_product(task)
    graph = graph or blocking_graph(product)
    order = [0, *(product.index(s.part) for s in task.steps)]
    steps = []
    for k, s in enumerate(task.steps, start=1):
        if "removal" not in s.inferred:
            steps.append(s)
            continue
        try:
            inferred = order_step(product, graph, order[k], order[:k])
        except ValueError:
            raise DualasmError(
                f"{task.source}: steps[{k - 1}].removal: not given, and {s.part} is not free of the parts "
                f"before it along any of {len(graph.directions)} directions; expected a removal direction, "
                "or an order in which it can go on by a straight move"
            ) from None
        length = insert_distance(inferred.depth) if "insert_distance" in s.inferred else s.insert_distance
        steps.append(dataclasses.replace(s, removal=inferred.removal, insert_distance=length))
    return dataclasses.replace(task, steps=tuple(steps), pending=False)


def with_free_cones(task: Task, *, graph: BlockingGraph | None = None) -> Task:
    """``task`` with the free cones of its placed parts worked out (``Task.free``): after each
    step, every placed part's directions along which it moves more than :data:`SEAT_SLACK_M`
    before it meets the rest of the sub-assembly, from the blocking graph of its meshes at their
    assembled poses (cached); a part with none is held and drops out. The task's own removal
    directions still set the insertions."""
    product = task_product(task)
    graph = graph or blocking_graph(product)
    order = [0, *(product.index(s.part) for s in task.steps)]
    free = []
    for k in range(1, len(task.steps) + 1):
        present = order[: k + 1]
        seated = []
        for s in task.steps[:k]:
            mask = graph.loose(product.index(s.part), present, SEAT_SLACK_M)
            if mask.any():
                seated.append(Seated(s.part, graph.directions[mask], s.threshold_deg))
        free.append(tuple(seated))
    return dataclasses.replace(task, free=tuple(free))


def other_orders(task: Task, count: int, *, graph: BlockingGraph | None = None) -> list[Task]:
    """Up to ``count`` tasks that assemble the same product onto the same base in other orders,
    the best first (see :func:`assembly_orders`); the task's own order is left out."""
    product = task_product(task)
    graph = graph or blocking_graph(product)
    own = [0, *(product.index(s.part) for s in task.steps)]
    orders = assembly_orders(product, graph, base=0, threshold_deg=task.threshold_deg, limit=count + 1)
    return [in_order(task, o) for o in orders if o.parts != own][:count]


def in_order(task: Task, order: AssemblyOrder) -> Task:
    """``task`` with its steps in ``order`` (an order of :func:`task_product`'s parts)."""
    names = [p.name for p in task.parts]
    threshold = {s.part: s.threshold_deg for s in task.steps}
    steps = tuple(
        Step(
            index=k,
            part=names[s.part],
            T_asm_part=task.T_asm_part(names[s.part]),
            removal=s.removal,
            insert_distance=insert_distance(s.depth),
            threshold_deg=threshold[names[s.part]],
        )
        for k, s in enumerate(order.steps, start=1)
    )
    parts = tuple(task.part(names[i]) for i in order.parts)
    return dataclasses.replace(task, parts=parts, steps=steps)
