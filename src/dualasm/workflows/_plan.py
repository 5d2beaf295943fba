"""Planning a product: the task's own order first, then, when it fails, other orders onto the same
base (the best first); every plan whose motions succeed judged in physics when asked."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from ..plan import Plan
from ..planner import PlanConfig, plan_task
from ..precedence import other_orders
from ..robot import Robot
from ..sim import PhysicsJudge, ReplayConfig, VerifyReport
from ..task import Task


@dataclass(frozen=True)
class OrderTried:
    """One assembly order planned, and how it went."""

    parts: tuple[str, ...]
    """The parts in the order they are assembled, the base first."""
    status: str
    reason: str


@dataclass(frozen=True, eq=False)
class PlanOutcome:
    plan: Plan
    """The first order's plan that solved, else the task's own order's."""
    tried: tuple[OrderTried, ...]
    """Every order planned, in turn (the task's own first)."""
    verdict: VerifyReport | None = None
    """The physics replay of ``plan`` (when judged and solved)."""


def plan_product(
    task: Task,
    robot: Robot,
    config: PlanConfig | None = None,
    *,
    seed: int = 0,
    orders: int = 1,
    physics: ReplayConfig | None = None,
    progress: Callable[[str], None] | None = None,
) -> PlanOutcome:
    """Plan ``task`` with ``seed``; when its order fails, up to ``orders - 1`` other orders onto
    the same base (ranked from the parts' assembled shapes), keeping the first that plans. With
    ``physics``, every plan whose motions succeed is replayed (a part leaving its seat rules out
    that step's choice and the search goes on). ``progress(text)`` hears what is being done."""
    say = progress or (lambda _text: None)
    judge = PhysicsJudge(physics) if physics is not None else None
    plan = _plan_one(task, robot, config, seed, judge, say, "")
    tried = [_tried(task, plan)]
    if not plan.solved and orders > 1:
        say("other orders: the blocking graph of the assembled parts")
        for k, other in enumerate(other_orders(task, orders - 1), start=2):
            attempt = _plan_one(other, robot, config, seed, judge, say, f"order {k}: ")
            tried.append(_tried(other, attempt))
            if attempt.solved:
                plan = attempt
                break
    verdict = judge.last if judge is not None and plan.solved else None
    return PlanOutcome(plan, tuple(tried), verdict)


def _plan_one(task, robot, config, seed, judge, say, what: str) -> Plan:
    config = config or PlanConfig().for_task(task)
    return plan_task(task, robot, seed=seed, config=config, judge=judge, progress=lambda t: say(f"{what}{t}"))


def _tried(task: Task, plan: Plan) -> OrderTried:
    return OrderTried(tuple(p.name for p in task.parts), plan.status, plan.reason)
