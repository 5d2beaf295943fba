"""Load a task (a built-in one by name, or a task file) and print what it holds: every part with
its mass, size and settled start pose on the table, and every step with the part it adds, its
removal direction, insertion length and gravity threshold.

    python examples/01_task.py rings
    python examples/01_task.py path/to/task.toml
"""

import sys

import numpy as np

from dualasm.task import load_task

task = load_task(sys.argv[1] if len(sys.argv) > 1 else "rings")
print(f"{task.name}: {task.description} (robot {task.robot})")
for p in task.parts:
    size_mm = " x ".join(f"{v * 1e3:.0f}" for v in p.part.extents)
    xyz = np.round(p.T_table_start[:3, 3], 3)
    pieces = len(p.part.pieces)
    print(f"  part {p.name:<8} {p.part.mass:.3f} kg, {size_mm} mm, {pieces} convex pieces, start {xyz} m")
for s in task.steps:
    print(
        f"  step {s.index}: {s.part} along -{np.round(s.removal, 3)} for {s.insert_distance * 1e3:.0f} mm, "
        f"kept seated while its removal direction stays {s.threshold_deg:.0f} deg from gravity"
    )
