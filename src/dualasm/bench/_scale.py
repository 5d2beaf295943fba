"""``dualasm bench scale``: how the planner grows with the number of parts, on two families of
synthetic tasks and on the Fabrica built-ins (and ``crossbar``, which needs a put-down).

- ``hub-K``: a long block with K branches on its faces (+z, +x, +y, -x, -y in that order, K = 2 … 5)
  and a loose ring slid onto each; 90 deg while no two branches are opposed, 80 deg after (a
  ring on a level branch stays by friction; at exactly 90 deg no orientation keeps opposed
  branches both above the horizontal). Six branches would put one under the block, which then
  could not rest on the table.
- ``plate-N``: N blocks on a tray with a handle (as ``blocks``: one row up to four blocks, two
  rows beyond), 175 deg. Its ``[space]`` asks for 80 positions in a box two to three times
  the default's each way (:data:`PLATE_SPACE`): with the hands 0.14 m apart on a longer or
  wider plate, the arms' elbows meet at every default position (plate-6: each pair tried).

Start poses come from the robot: the hub where the holding arm reaches it from above and clear
of the arms at home (the tray where ``blocks`` has its tray, growing away from its handle), the
parts the other arm fetches on a grid of its reach, below the arms at home. Each plan runs in a
process of its own, so its peak memory is its own (``ru_maxrss``)."""

from __future__ import annotations

import csv
import resource
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass
from multiprocessing import get_context
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ..errors import DualasmError
from ..task import Task, load_task, parse_task

#: The hub's branch directions, in the order they are added, and the ring's rotation onto each.
HUB_BRANCHES = (
    ((0, 0, 1), (0, 0, 0)),
    ((1, 0, 0), (0, 90, 0)),
    ((0, 1, 0), (-90, 0, 0)),
    ((-1, 0, 0), (0, -90, 0)),
    ((0, -1, 0), (90, 0, 0)),
)
#: The hub is long along x, so a hand can hold it by its -x end, clear of every ring [m].
HUB_SIZE, BRANCH_LENGTH = (0.11, 0.05, 0.05), 0.06
#: The plate's blocks: their size and pitch, and the free length at the handle's end [m].
BLOCK, PITCH, HOLD_END = 0.025, 0.036, 0.14
#: Up to this many blocks go in one row; more in two rows this far apart [m].
ONE_ROW, ROW_PITCH = 4, 0.05
#: Where the plate's handle end lies on the table (x, y) [m]; the plate runs from there to +y.
PLATE_END = (0.30, 0.03)
#: The plate's assembly positions: how many, and the box they fill [m].
PLATE_SPACE = {"positions": 80, "center": [0.34, 0.0, 0.14], "half_extent": [0.1, 0.2, 0.08]}
#: Parts the other arm fetches start on a grid leaving this much [m] between them.
START_GAP = 0.03
FABRICA = ("fabrica-beam", "fabrica-plumbers-block", "fabrica-gamepad", "fabrica-car")


def hub_parts(k: int) -> tuple[dict, list[dict]]:
    """The base's and rings' part tables and the steps of ``hub-k`` (start poses still to place)."""
    if not 1 <= k <= len(HUB_BRANCHES):
        raise DualasmError(f"bench scale: hub-{k}: expected 1 to {len(HUB_BRANCHES)} branches")
    branches = [{"direction": list(d), "length": BRANCH_LENGTH} for d, _ in HUB_BRANCHES[:k]]
    base = {
        "name": "hub",
        "builder": "branched_base",
        "params": {"size": list(HUB_SIZE), "branches": branches},
    }
    steps = []
    for i, (d, rpy) in enumerate(HUB_BRANCHES[:k], start=1):
        centre = np.array([0.0, 0.0, HUB_SIZE[2] / 2]) + np.array(d, dtype=float) * np.array(HUB_SIZE) / 2
        steps.append(
            {
                "part": f"ring{i}",
                "pose": {"xyz": centre.tolist(), "rpy_deg": list(rpy)},
                "removal": [float(v) for v in d],
                "insert_distance": 0.045,
            }
        )
    return base, steps


def plate_parts(n: int) -> tuple[dict, list[dict]]:
    """A tray with ``n`` blocks: one row up to :data:`ONE_ROW` blocks, two rows beyond (the
    block in front of the other first, column by column from the handle's end)."""
    if n < 1:
        raise DualasmError(f"bench scale: plate-{n}: expected at least one block")
    rows = 1 if n <= ONE_ROW else 2
    columns = -(-n // rows)
    length, width = PITCH * columns + HOLD_END, 0.07 if rows == 1 else 0.11
    base = {
        "name": "plate",
        "builder": "tray",
        "params": {"size": [length, width, 0.012], "handle": [0.015, 0.05, 0.05]},
    }
    x0 = -length / 2 + HOLD_END
    ys = (0.0,) if rows == 1 else (-ROW_PITCH / 2, ROW_PITCH / 2)
    steps = [
        {
            "part": f"block{i + 1}",
            "pose": {"xyz": [x0 + PITCH * (i // rows), ys[i % rows], 0.012], "rpy_deg": [0, 0, 0]},
            "removal": [0.0, 0.0, 1.0],
            "insert_distance": 0.03,
        }
        for i in range(n)
    ]
    return base, steps


def synthetic_task(family: str, size: int) -> Task:
    """``hub-K`` or ``plate-N`` as a task, laid out on the table of NEXTAGE (see the module)."""
    from ..authoring import Headroom, ReachMap, reach_layout
    from ..parts import build
    from ..robot import Robot

    robot = Robot.load("nextage")
    if family == "hub":
        base, steps = hub_parts(size)
        added = [{"name": s["part"], "builder": "ring"} for s in steps]
        threshold = 90.0 if size <= 3 else 80.0
        base_rpy = [0, 0, 0]
    elif family == "plate":
        base, steps = plate_parts(size)
        added = [
            {"name": s["part"], "builder": "block", "params": {"size": [BLOCK, BLOCK, BLOCK]}} for s in steps
        ]
        threshold = 175.0
        base_rpy = [0, 0, 90]
    else:
        raise DualasmError(f"bench scale: unknown family {family!r}; expected hub or plate")
    data = {
        "name": f"{family}-{size}",
        "robot": "nextage",
        "description": f"bench scale: {family} with {size} parts to add",
        "gravity": {"threshold_deg": threshold},
        **({"space": PLATE_SPACE} if family == "plate" else {}),
        "parts": [base, *added],
        "steps": steps,
    }
    path = Path(f"<bench scale>/{family}-{size}.toml")
    meshes = [build(p["builder"], p.get("params"))[0] for p in data["parts"]]
    reach = (ReachMap.measure(robot, "left"), ReachMap.measure(robot, "right"))
    room = Headroom.measure(robot)
    rest = [m.vertices @ _rpy(base_rpy if i == 0 else (0, 0, 0)).T for i, m in enumerate(meshes)]
    footprints = [np.ptp(v, axis=0)[:2] for v in rest]
    heights = [float(np.ptp(v[:, 2])) for v in rest]
    if family == "plate":  # as `blocks` lays it out: the handle's end where the left hand holds it
        spot = [np.array([PLATE_END[0], PLATE_END[1] + footprints[0][1] / 2])]
    else:
        spot = reach_layout(footprints[:1], reach, heights[:1], room)
    starts = None
    if spot is not None:
        starts = _grid_starts(footprints[1:], heights[1:], reach[1], room, apart=(spot[0], footprints[0]))
    if spot is None or starts is None:
        raise DualasmError(f"bench scale: {family}-{size}: its parts do not all fit where the arms reach")
    for i, part in enumerate(data["parts"]):
        xy = spot[0] if i == 0 else starts[i - 1]
        centre = (rest[i].min(axis=0) + rest[i].max(axis=0))[:2] / 2
        part["start"] = {
            "xyz": [float(xy[0] - centre[0]), float(xy[1] - centre[1]), 0.0],
            "rpy_deg": base_rpy if i == 0 else [0, 0, 0],
        }
    return parse_task(data, path)


def _rpy(rpy_deg) -> np.ndarray:
    from ..geometry import rpy_to_matrix

    return rpy_to_matrix(np.radians(np.asarray(rpy_deg, dtype=float)))


def _grid_starts(
    footprints, heights, reach, room, pitch: float | None = None, apart: tuple | None = None
) -> list[np.ndarray] | None:
    """Centres on a grid (default pitch: :data:`START_GAP` between the largest parts), each
    where the arm reaches from above, below the robot at home and :data:`START_GAP` from the
    part ``apart`` (centre, footprint), the nearest to the middle of what the arm reaches first."""
    pitch = pitch or float(np.max(footprints)) + START_GAP
    xs = np.arange(0.0, 0.7, pitch)
    ys = np.arange(-0.6, 0.2, pitch)
    grid = np.stack(np.meshgrid(xs, ys, indexing="ij"), axis=-1).reshape(-1, 2)
    out, taken = [], np.zeros(len(grid), dtype=bool)
    middle = reach.cells.mean(axis=0)
    for f, h in zip(footprints, heights, strict=True):
        ok = ~taken & reach.contains(grid) & (room.under(grid, f) >= h + 0.01)
        if apart is not None:
            ok &= np.any(np.abs(grid - apart[0]) >= (f + apart[1]) / 2 + START_GAP, axis=1)
        if not ok.any():
            return None
        i = int(np.argmin(np.where(ok, np.linalg.norm(grid - middle, axis=1), np.inf)))
        taken[i] = True
        out.append(grid[i])
    return out


def scale_task(name: str) -> Task:
    """``hub-K`` or ``plate-N`` (synthetic, see the module), else a built-in task or task file."""
    family, _, size = name.partition("-")
    if family in ("hub", "plate") and size.isdigit():
        return synthetic_task(family, int(size))
    return load_task(name)


def check_scale_names(names: list[str]) -> None:
    """Every name a task ``bench scale`` can plan (before any is planned): ``hub-K`` with K from 1
    to the branches there are, ``plate-N`` with N at least 1, else a built-in task or task file."""
    from ..task import resolve_task

    for name in names:
        family, _, size = name.partition("-")
        if family == "hub" and size.isdigit():
            hub_parts(int(size))
        elif family == "plate" and size.isdigit():
            plate_parts(int(size))
        else:
            resolve_task(name)


def family_of(name: str) -> str:
    family, _, size = name.partition("-")
    return family if family in ("hub", "plate") and size.isdigit() else name.split("-", maxsplit=1)[0]


#: What ``bench scale`` plans by default: both synthetic families over their sizes, the Fabrica
#: built-ins, and ``crossbar`` (which only a put-down of the sub-assembly plans).
SCALE_DEFAULT_TASKS = (
    *(f"hub-{k}" for k in range(2, len(HUB_BRANCHES) + 1)),
    *(f"plate-{n}" for n in range(2, 11, 2)),
    *FABRICA,
    "crossbar",
)
SCALE_QUICK_TASKS = ("hub-2", "plate-2")


@dataclass(frozen=True)
class ScaleRow:
    task: str
    family: str
    steps: int
    seed: int
    status: str
    plan_s: float
    """The planner's own wall time (imports and process start excluded)."""
    poses_tried: int
    pairs_tried: int
    peak_mib: float
    """Peak resident memory of the process that planned it [MiB]."""
    reason: str


def _plan_one(name: str, seed: int) -> ScaleRow:
    from ..planner import plan_task
    from ..robot import Robot

    try:
        task = scale_task(name)
    except DualasmError as e:  # a size that cannot be laid out on this robot's table: a row saying so
        return ScaleRow(name, family_of(name), 0, seed, "not laid out", 0.0, 0, 0, 0.0, str(e))
    robot = Robot.load(task.robot)
    t = time.perf_counter()
    plan = plan_task(task, robot, seed=seed)
    wall = time.perf_counter() - t
    counts = plan.stats.counts
    return ScaleRow(
        task.name,
        family_of(name),
        len(task.steps),
        seed,
        plan.status,
        wall,
        counts.poses_tried,
        counts.pairs_tried,
        resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        plan.reason,
    )


def bench_scale(
    names: list[str], seeds: list[int], progress: Callable[[ScaleRow], None] | None = None
) -> list[ScaleRow]:
    """Plan every task of ``names`` (see :func:`scale_task`) once per seed, each in a fresh
    process (one at a time, so the plans do not compete for the cores)."""
    rows = []
    spawn = get_context("spawn")
    for name in names:
        for seed in seeds:
            with ProcessPoolExecutor(max_workers=1, mp_context=spawn) as pool:
                row = pool.submit(_plan_one, name, seed).result()
            rows.append(row)
            if progress is not None:
                progress(row)
    return rows


class ScaleSummary(NamedTuple):
    """One task's plans over the seeds."""

    task: str
    family: str
    steps: int
    solved: str
    """``k/n`` plans solved."""
    median_s: float
    p90_s: float
    poses_tried: float
    """Medians over the seeds ..."""
    pairs_tried: float
    peak_mib: float
    """The largest peak resident memory [MiB]."""


def summarise_scale(rows: list[ScaleRow]) -> list[ScaleSummary]:
    """Per task: steps, plans solved, median plan time, poses and pairs tried, peak memory."""
    out = []
    for name in dict.fromkeys(r.task for r in rows):
        mine = [r for r in rows if r.task == name]
        times = [r.plan_s for r in mine]
        out.append(
            ScaleSummary(
                name,
                mine[0].family,
                mine[0].steps,
                f"{sum(r.status == 'solved' for r in mine)}/{len(mine)}",
                float(np.median(times)),
                float(np.percentile(times, 90)),
                float(np.median([r.poses_tried for r in mine])),
                float(np.median([r.pairs_tried for r in mine])),
                max(r.peak_mib for r in mine),
            )
        )
    return out


def write_scale(rows: list[ScaleRow], folder: Path, machine: str) -> list[Path]:
    """``scale.csv`` (every plan), ``scale.md`` (the summary) and, with matplotlib, ``scale.png``
    (median plan time against steps, per family)."""
    folder.mkdir(parents=True, exist_ok=True)
    with open(folder / "scale.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(asdict(rows[0])))
        writer.writeheader()
        writer.writerows(asdict(r) for r in rows)
    summary = summarise_scale(rows)
    lines = [
        "# dualasm bench scale",
        "",
        machine,
        "",
        "| task | steps | solved | median [s] | p90 [s] | poses tried | pairs tried | peak [MiB] |",
        "|---|---|---|---|---|---|---|---|",
        *(
            f"| {s.task} | {s.steps} | {s.solved} | {s.median_s:.2f} | {s.p90_s:.2f} | "
            f"{s.poses_tried:.0f} | {s.pairs_tried:.0f} | {s.peak_mib:.0f} |"
            for s in summary
        ),
        "",
    ]
    failed: dict[str, str] = {}
    for r in rows:
        if r.status != "solved":
            failed.setdefault(r.task, r.reason)
    if failed:
        lines += ["Why the plans that failed did (the first seed's reason):", ""]
        lines += [f"- {task}: {reason}" for task, reason in failed.items()] + [""]
    written = [folder / "scale.csv", folder / "scale.md"]
    plot = _plot(summary, folder / "scale.png")
    if plot is not None:
        lines += ["![median plan time against steps](scale.png)", ""]
        written.append(plot)
    (folder / "scale.md").write_text("\n".join(lines))
    return written


def _plot(summary: list[ScaleSummary], path: Path) -> Path | None:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return None
    fig, ax = plt.subplots(figsize=(5, 3.5), dpi=120)
    for family in dict.fromkeys(s.family for s in summary):
        mine = sorted((s for s in summary if s.family == family), key=lambda s: s.steps)
        x, y = np.array([s.steps for s in mine]), np.array([s.median_s for s in mine])
        solved = np.array([not s.solved.startswith("0/") for s in mine])
        line = ax.plot(x, y, linestyle="-" if family in ("hub", "plate") else "none", alpha=0.5)[0]
        ax.plot(x[solved], y[solved], "o", color=line.get_color(), label=family)
        ax.plot(x[~solved], y[~solved], "x", color=line.get_color(), markersize=8)
    ax.plot([], [], "x", color="grey", label="none solved")
    ax.set_xlabel("steps (parts added)")
    ax.set_ylabel("median plan time [s]")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path
