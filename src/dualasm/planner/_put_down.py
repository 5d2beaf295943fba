"""Put-down and re-grasp of the sub-assembly: where no holding grasp leaves room for every
later insertion, the hand holds the sub-assembly for the first steps only, sets it down where it
took the base from (the same pose: the spot is free and the hand reached it there), lets go and
a hand takes it up again with another grasp for the rest. Each part seated on it must stay
seated by gravity alone as it is carried to the table and set down (the table does not hold
it until it is down), and stays so as it rests there."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace

import numpy as np

from ..geometry.tolerances import CONTACT
from ._context import Setting
from ._select import Exclusions, Memory, StepChoice, held_by, select_all
from ._table import T_world_asm_on_table, _lowest, unsupported


def select_put_down(
    setting: Setting,
    *,
    rng: np.random.Generator,
    arms: tuple[str, ...],
    exclude: Exclusions,
    deadline: float = math.inf,
    spent: Callable[[StepChoice], None] | None = None,
    memory: Memory | None = None,
) -> tuple[list[StepChoice], str]:
    """Choices for every step with one put-down: a hand holds the sub-assembly for steps 1 to
    ``j``, sets it down where the base started, and a hand (of ``arms``) takes it up for steps
    ``j + 1`` on; the first ``j`` from 1 up for which a hand can take it up is tried, and where
    a hand cannot hold it up to that ``j`` no later one is (it would have to hold it for more
    steps with fewer grasps: those clear of more insertions and parts). The choices (step
    ``j``'s marked ``put_down``) and ``""``, or ``[]`` and why none works."""
    task = setting.task
    T_rest = T_world_asm_on_table(setting)
    reasons = []
    for j in range(1, len(task.steps)):
        why = unsupported(setting, j, T_rest, table=False)
        if why:
            reasons.append(f"after step {j}: {why}")
            continue
        seats = {s.part: T_rest @ task.T_asm_part(s.part) for s in task.steps[:j]}
        low = min(_lowest(task.part(n).part.mesh.vertices, T[None]) for n, T in seats.items())
        if low < setting.table_height - CONTACT:
            reasons.append(f"after step {j}: a part on the base would reach into the table")
            continue
        later = setting.taken_up_at(j + 1, {**setting.layout, **seats})
        rest: list[StepChoice] = []
        for arm in arms:
            rest = held_by(
                later, arm, rng=rng, exclude=exclude, deadline=deadline, spent=spent, memory=memory
            )
            if rest[-1].solved:
                break
        if not rest or not rest[-1].solved:
            reasons.append(f"after step {j}: {rest[-1].reason if rest else 'no arm'}")
            continue
        first = select_all(
            setting.held_until(j),
            rng=rng,
            arms=arms,
            exclude=exclude,
            deadline=deadline,
            spent=spent,
            memory=memory,
        )
        if len(first) == j and first[-1].solved:
            return [*first[:-1], replace(first[-1], put_down=True), *rest], ""
        reasons.append(f"up to step {j}: {first[-1].reason if first else 'no step'}")
        break
    return [], "; ".join(reasons) or "a single step"
