"""The assembly space: positions in front of the robot × orientations (directions of a
polyhedron or icosphere × spins about them), and how many assembly poses the gravity filter
leaves for each step (every part placed so far kept within its threshold of gravity).

    python examples/04_assembly_space.py blocks
"""

import sys

from dualasm.geometry import DIRECTION_SETS
from dualasm.space import AssemblySpace, SpaceConfig
from dualasm.task import load_task

task = load_task(sys.argv[1] if len(sys.argv) > 1 else "blocks")
for name in DIRECTION_SETS:
    space = AssemblySpace.for_task(task, SpaceConfig(orientations=name, spins=6, positions=4))
    kept = [len(space.for_step(task, s.index)) for s in task.steps]
    print(f"{name:<13} {len(space):5d} poses; after the gravity filter, per step: {kept}")
