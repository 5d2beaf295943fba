"""The gravity filter says why it leaves no pose."""

import dataclasses


def test_an_empty_gravity_filter_names_the_parts_that_pull_apart():
    from dualasm.space import AssemblySpace
    from dualasm.task import load_task

    task = load_task("fabrica-car")  # its wheels slide off their axles along +y and -y
    space = AssemblySpace.for_task(task)
    assert len(space.for_step(task, 3)) == 0
    why = space.why_none_seated(task, 3)
    assert "part5 and part3 slide off 180 deg apart" in why
    assert "keeps every placed part 90.0 deg from gravity" in why
    lower = tuple(dataclasses.replace(s, threshold_deg=89.0) for s in task.steps)
    assert len(space.for_step(dataclasses.replace(task, steps=lower), 3)) > 0  # below 90: poses
