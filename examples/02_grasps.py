"""Grasps on the planar facets of a task's parts (parallel-jaw pairs on anti-parallel facets),
how many of them the table and the other parts leave free at the start poses, and the stable
placements a part can rest on (the regrasp graph joins placements that share a grasp).

    python examples/02_grasps.py rings
"""

import sys

import numpy as np

from dualasm.placements import regrasp_graph
from dualasm.robot import Robot
from dualasm.space import GASpace
from dualasm.task import load_task

task = load_task(sys.argv[1] if len(sys.argv) > 1 else "rings")
robot = Robot.load(task.robot)
ga = GASpace.build(task, robot.arm("left").gripper)  # cached on disk after the first time
h = robot.config.table.height
for p in task.parts:
    grasps, placements = ga.grasps[p.name], ga.placements[p.name]
    free = ga.free_at_start(p.name, h)
    graph = regrasp_graph(placements)
    print(
        f"{p.name:<8} {len(grasps):4d} grasps (jaw widths {grasps.width.min() * 1e3:.1f}-"
        f"{grasps.width.max() * 1e3:.1f} mm), {int(free.sum()):4d} free where it starts; "
        f"{len(placements)} stable placements, {graph.number_of_edges()} regrasp edges"
    )
    best = int(np.argmax(placements.margin))
    print(
        f"         most stable placement {best}: centre of mass {placements.margin[best] * 1e3:.1f} mm inside"
    )
