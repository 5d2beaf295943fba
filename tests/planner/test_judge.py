"""A judge of whole plans (such as the physics replay) rejects a step's choice: the planner rules
that choice out, as after a failed motion, and plans again."""

from __future__ import annotations

from dualasm.planner import plan_task
from dualasm.task import load_task


def test_a_rejected_choice_is_not_chosen_again(nextage):
    seen = []

    def judge(plan):
        c = plan.steps[1]
        seen.append((c.pose, c.hold_grasp, c.add_grasp))
        return (2, "step 2 rejected for the test") if len(seen) == 1 else None

    plan = plan_task(load_task("rings"), nextage, seed=0, judge=judge)
    assert plan.status == "solved" and len(seen) == 2
    assert seen[1] != seen[0]
    c = plan.steps[1]
    assert (c.pose, c.hold_grasp, c.add_grasp) == seen[1]


def test_a_judge_that_rejects_everything_fails_the_plan_with_its_reason(nextage):
    plan = plan_task(load_task("rings"), nextage, seed=0, judge=lambda plan: (1, "never good enough"))
    assert plan.status == "failed" and "never good enough" in plan.reason
