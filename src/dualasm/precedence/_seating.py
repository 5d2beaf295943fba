"""Whether gravity can keep a sub-assembly's loose parts seated at all: for each step, the best
orientation's margin over the threshold (every free direction of every loose part more than the
threshold from gravity), and, where no orientation has one, why: the directions it is free along
(a pin in a through-hole, free both ways along its axis, has none at 90 deg)."""

from __future__ import annotations

import numpy as np

from ..geometry import Array, directions
from ..task import Seated, Task

#: Gravity directions tried (an icosphere's vertices, about 8 deg apart).
GRAVITY_SPHERE = "icosphere3"


def seating_margin(seated: tuple[Seated, ...] | list[Seated], gravity: Array | None = None) -> float:
    """How far [deg] the best of the unit ``gravity`` directions ``(g, 3)`` (default: an
    icosphere's; with the opposite of each direction and of their mean) keeps every direction of
    ``seated`` past its threshold: the largest over gravity of the smallest angle less threshold;
    ``inf`` with nothing to keep seated; zero or less when no orientation keeps them all."""
    if not seated:
        return float("inf")
    rows = np.vstack([s.directions for s in seated])
    mean = rows.mean(axis=0)
    g = np.vstack(  # and straight against each direction and their mean (a thin cone's best)
        [
            directions(GRAVITY_SPHERE) if gravity is None else gravity,
            -rows,
            -mean[None] / max(np.linalg.norm(mean), 1e-12),
        ]
    )
    thresholds = np.concatenate([np.full(len(s.directions), s.threshold_deg) for s in seated])
    angle = np.degrees(np.arccos(np.clip(g @ rows.T, -1.0, 1.0)))  # (g, m)
    return float((angle - thresholds).min(axis=1).max())


def unseatable(task: Task) -> list[str]:
    """For each step after which no orientation keeps its loose parts seated (``task.seated``:
    with free cones worked out, every free direction), one line: the step, the parts and the
    directions they are free along, and the best angle any orientation reaches."""
    g = directions(GRAVITY_SPHERE)
    out = []
    for k in range(1, len(task.steps) + 1):
        seated = task.seated(k)
        if task.free is not None:  # a part step k locks in is loose until the step's part is in
            seated = (*seated, *task.seated(k - 1))
        margin = seating_margin(seated, g)
        if margin > 1e-9:  # the gravity filter is strict: an angle at the threshold fails
            continue
        widest: dict[str, Seated] = {}  # a part's widest cone (before later parts narrow it)
        for s in seated:
            if s.part not in widest or len(s.directions) > len(widest[s.part].directions):
                widest[s.part] = s
        loose = "; ".join(f"{p} is free along {describe_directions(s.directions)}" for p, s in widest.items())
        thresholds = sorted({s.threshold_deg for s in seated})
        out.append(
            f"step {k} ({task.steps[k - 1].part}): no orientation keeps every loose part's free directions "
            f"more than {'/'.join(f'{t:g}' for t in thresholds)} deg from gravity ({loose}; the best "
            f"orientation reaches {thresholds[0] + margin:.1f} deg): it needs support the holding hand does "
            "not give (a lower threshold_deg where friction holds it, or another order)"
        )
    return out


def describe_directions(d: Array, most: int = 3) -> str:
    """A few words on unit directions ``(m, 3)``: each one when there are few, else how many and
    their mean."""
    fmt = lambda v: "[" + ", ".join(f"{x + 0.0:.2f}" for x in v) + "]"  # noqa: E731  (+ 0.0: no -0.00)
    shown = list(dict.fromkeys(fmt(v) for v in d))  # each once, as printed
    if len(shown) <= most:
        return " and ".join(shown)
    mean = d.mean(axis=0)
    norm = np.linalg.norm(mean)
    around = f" around {fmt(mean / norm)}" if norm > 1e-6 else " on every side"
    return f"{len(d)} directions{around}"
