"""The tables of ``dualasm bench paper`` from its sweep's results, with the paper's figures
beside ours: Markdown (``paper.md``), every plan as a CSV row (``paper.csv``) and plots
(``paper-*.png``, with matplotlib)."""

from __future__ import annotations

import csv
import statistics
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ._paper import ORIENTATION_SETS, POSITIONS, SPINS, TASKS, PaperCells
from ._sweep import Cell, Results

SET_NAMES = {"rings": "Set 1 (rings)", "blocks": "Set 2 (blocks)"}
#: The paper's Table 2 [s]: first pose and IK, the remaining ones, first RRT, the remaining.
PAPER_T2 = {"rings": (34.95, 18.23, 42.74, 26.58), "blocks": (12.34, 7.84, 21.73, 17.69)}
#: Table 3 [s], by selection order (its columns are headed Set 1 and Set 2, see the notes).
PAPER_T3 = {1: (1.14, 150.17, "1·n"), 2: (6.31, 88.96, "m·n")}
#: Tables 4 and 6: the grasp counts (right · left) of the columns, then times [s].
PAPER_GRASPS = ((200, 234), (256, 348), (320, 456), (420, 614), (596, 772))
PAPER_T4 = {3: (None, 91, 124, 144, 212), 4: (90, 94, 130, 149, 227), 5: (92, 101, 133, 152, 249)}
PAPER_T6 = {
    "CD1": (20, 22, 34, 41, 63),
    "IK1": (9, 11, 20, 23, 41),
    "RRT1": (33, 32, 36, 39, 43),
    "CD2": (8, 10, 16, 20, 36),
    "IK2": (5, 5, 9, 9, 17),
    "RRT2": (15, 14, 15, 17, 27),
    "SUM": (90, 94, 130, 149, 227),
}
#: Table 5, by our set: the paper's name, orientations, t full [s], discovery [%], t discovery [s].
PAPER_T5 = {
    "tetrahedron": ("Tetrahedron", 24, 1500, 16.7, 390),
    "cube": ("Hexahedron", 48, 3203, 14.5, 419),
    "octahedron": ("Octahedron", 36, 1924, 13.9, 334),
    "icosahedron": ("Icosahedron", 72, 4447, 18.3, 370),
    "dodecahedron": ("Icosphere Lv1", 120, 7454, 16.7, 341),
    "icosphere1": ("Icosphere Lv2", 252, 14913, 19.4, 304),
}
#: Our processes as the paper's: motion is RRT-Connect with the smoothing and straight moves.
MOTION = ("rrt", "smooth", "linear")

INCONSISTENCIES = """\
- **Table 1 against the text.** Table 1 gives 5 assembly positions and 14913 orientations; the
  text gives 4 positions and 252 orientations (icosphere level 2). 14913 is Table 5's t full for
  252 orientations, a time, not a count. We took the text's 4 and 252.
- **"Level 1" and "level 2".** Table 5's counts 24, 48, 36, 72, 120, 252 are the vertices of the
  tetrahedron (4), cube (8), octahedron (6), icosahedron (12), dodecahedron (20) and the
  once-subdivided icosahedron (42), each × 6 spins. So its "Icosphere Lv1" (120) is the
  20-vertex dodecahedron, not an icosphere, and its "Lv2" (252) is the 42-vertex icosphere that
  we call `icosphere1`.
- **Table 2 against the text and Table 4.** Table 2's four times add up to 122.5 s for Set 1
  and 59.6 s for Set 2, while the text says both were solved in less than a minute. Table 4
  gives 90 s for the same settings (200 · 234 grasps, 4 positions), which matches neither set.
  Table 4's row of 4 positions is Table 6's SUM row, and Table 6's processes add up to it.
- **Table 3's columns.** They are headed Set 1 and Set 2, but the last row gives 1·n and m·n,
  the pairs of selection orders 1 and 2. So we read the columns as the two orders, on a set
  the paper does not name, and we measure both orders on both sets.
- **Captions.** Tables 4 and 6 are both captioned "Comparison of the two selection orders",
  which is Table 3's caption; they compare grasp counts and processes.
- **Table 5's times.** Its t full (1500 to 14913 s) and t discov (304 to 419 s) are one to two
  orders above Table 2's totals. The paper does not say which set Table 5 was measured on; we
  give both.
"""


def _values(results: Results, cells: Sequence[Cell], key=None) -> list[float]:
    rows = results.of(cells)
    return [float(key(r) if key else r["wall_s"]) for r in rows]


def _mean(values: list[float]) -> str:
    if not values:
        return "n/a"
    m = statistics.fmean(values)
    if len(values) == 1:
        return f"{m:.3g} s"
    return f"{m:.3g} s ({min(values):.3g}–{max(values):.3g})"


def _timed(results: Results, cells: Sequence[Cell]) -> str:
    """The mean plan time of ``cells``, and how many were solved when not all were."""
    rows = results.of(cells)
    solved = sum(r["status"] == "solved" for r in rows)
    shown = _mean([r["wall_s"] for r in rows])
    return shown if solved == len(rows) else f"{shown}, {solved}/{len(rows)} solved"


def _solved(results: Results, cells: Sequence[Cell]) -> str:
    rows = results.of(cells)
    return f"{sum(r['status'] == 'solved' for r in rows)}/{len(rows)}"


def _ik(part: str):
    return lambda r: r[part]["cd"] + r[part]["ik"]


def _motion(part: str):
    return lambda r: sum(r[part][k] for k in MOTION)


def _table(head: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    return lines + ["| " + " | ".join(r) + " |" for r in rows]


def _section(title: str, text: str, head: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    """A table's heading, what it measures, and the table."""
    return [title, "", text, "", *_table(head, rows)]


def _grasp_label(results: Results, cells: Sequence[Cell], task: str) -> str:
    """The grasp counts of a column: the base's · the first part's (the holding and the
    assembling hand's candidates at step 1)."""
    for c in cells:
        r = results.done.get(c.key)
        if r is not None:
            g = list(r["grasps"].values())
            return f"{g[0]} · {g[1]}"
    return f"? ({task})"


def table2(cells: PaperCells, results: Results) -> list[str]:
    sizes = cells.sizes
    rows = []
    what = (
        ("First assembly pose and IK", _ik("first")),
        ("The remaining assembly poses and IK", _ik("later")),
        ("First gravity-constrained RRT", _motion("first")),
        ("The remaining gravity-constrained RRT", _motion("later")),
    )
    base = {t: cells.grid.get((t, sizes.approaches[0], POSITIONS), []) for t in TASKS}
    for i, (label, key) in enumerate(what):
        row = [label]
        for t in TASKS:
            row += [_mean(_values(results, base[t], key)), f"{PAPER_T2[t][i]:g} s"]
        rows.append(row)
    rows.append(
        ["Whole plan (wall)"]
        + [v for t in TASKS for v in (_mean(_values(results, base[t])), f"{sum(PAPER_T2[t]):.1f} s")]
    )
    rows.append(["Plans solved"] + [v for t in TASKS for v in (_solved(results, base[t]), "")])
    head = ["", *(v for t in TASKS for v in (f"{SET_NAMES[t]}: ours", "paper"))]
    return _section(
        "## Table 2: time per stage",
        f"Mean over {sizes.runs} seeds (lowest–highest). Poses and IK: the collision checks and IK of "
        "choosing the step (our cd + ik); RRT: the motions (rrt + smoothing + straight moves). "
        "The paper's total is the sum of its four rows.",
        head,
        rows,
    )


def table3(cells: PaperCells, results: Results) -> list[str]:
    sizes = cells.sizes
    head = [
        "",
        *(f"{SET_NAMES[t]}, order {o}" for t in TASKS for o in (1, 2)),
        "paper, order 1",
        "paper, order 2",
    ]

    def pairs(r):
        h, a = r["chosen_from"]
        return f"{h}·{a}"

    rows = []
    for unlucky, label in (
        (False, "With IK-feasible grasps"),
        (True, f"Feasible only at trial {sizes.trial}"),
    ):
        row = [label]
        for t in TASKS:
            for o in (1, 2):
                row.append(_timed(results, cells.orders[(t, o, unlucky)]))
        rows.append([*row, *(f"{PAPER_T3[o][1 if unlucky else 0]:g} s" for o in (1, 2))])
    row = ["Candidate pairs at step 1 (holding · assembling)"]
    for t in TASKS:
        for o in (1, 2):
            got = results.of(cells.orders[(t, o, False)])
            row.append(", ".join(sorted({pairs(r) for r in got if r["status"] == "solved"})) or "n/a")
    rows.append([*row, PAPER_T3[1][2], PAPER_T3[2][2]])
    return _section(
        "## Table 3: the two selection orders",
        f"Mean over {sizes.runs} seeds. At trial {sizes.trial}: the first {sizes.trial - 1} plans that "
        "the search completes are rejected at step 1 (each rejection excludes that step's pose and "
        "grasp pair, as a failed motion does), so the time covers "
        f"{sizes.trial} whole searches and their motions. Candidate pairs: the valid pairs each order "
        "produced at the pose it chose (distinct holding grasps · assembling grasps), over the seeds.",
        head,
        rows,
    )


def table4(cells: PaperCells, results: Results) -> list[str]:
    sizes = cells.sizes
    out = [
        "## Table 4: grasp counts × assembly positions",
        "",
        f"Mean plan time over {sizes.runs} seeds. Columns: the grasp density (approach directions "
        "per closing axis, each set holding the one before) and the grasps it gives to the base · "
        "the first part. The paper's columns are its right · left grasp counts.",
    ]
    for t in TASKS:
        head = ["positions"] + [
            f"{a} approaches: {_grasp_label(results, cells.grid[(t, a, sizes.positions[0])], t)}"
            for a in sizes.approaches
        ]
        rows = [
            [str(n)] + [_timed(results, cells.grid[(t, a, n)]) for a in sizes.approaches]
            for n in sizes.positions
        ]
        out += ["", f"### {SET_NAMES[t]}", "", *_table(head, rows)]
    head = ["positions"] + [f"{r} · {le}" for r, le in PAPER_GRASPS]
    rows = [[str(n)] + [f"{v} s" if v else "NA" for v in PAPER_T4[n]] for n in (3, 4, 5)]
    return [*out, "", "### The paper", "", *_table(head, rows)]


def table5(cells: PaperCells, results: Results, rng_seed: int = 0) -> list[str]:
    sizes = cells.sizes
    out = [
        "## Table 5: orientation sets",
        "",
        f"Each set's directions × spins at {sizes.set_positions} assembly position"
        f"{'s' if sizes.set_positions > 1 else ''} ({', '.join(f'{t}: {SPINS[t]} spins' for t in TASKS)}). "
        "Every pose the gravity filter keeps for step 1 is planned with step 1 kept to it (later "
        "steps free); the others cannot start a plan and count as failures that cost nothing. "
        "t full: the time of all those plans; discovery rate: the share of the set's poses whose "
        "plan succeeds; t discovery (random): the mean time of a search trying the poses in random "
        "order until one succeeds, over 1000 orders drawn from the exhaustive results; "
        f"our search: the planner's own search over the set, mean over {sizes.runs} seeds.",
    ]
    rng = np.random.default_rng(rng_seed)
    for t in TASKS:
        rows = []
        for name in sizes.sets:
            n, forced = cells.forced[(t, name)]
            got = results.of(forced)
            times = np.array([r["wall_s"] for r in got] + [0.0] * (n - len(forced)))
            ok = np.array([r["status"] == "solved" for r in got] + [False] * (n - len(forced)))
            complete = len(got) == len(forced)
            rows.append(
                [
                    name,
                    str(n // max(sizes.set_positions, 1)),
                    str(n),
                    str(len(forced)),
                    f"{times.sum():.1f} s" if complete else "n/a",
                    f"{ok.mean():.1%}" if complete and n else "n/a",
                    _random_discovery(times, ok, rng) if complete else "n/a",
                    _mean(_values(results, cells.search[(t, name)])),
                    _solved(results, cells.search[(t, name)]),
                ]
            )
        head = [
            "set",
            "orientations",
            "poses",
            "kept for step 1",
            "t full",
            "discovery rate",
            "t discovery (random)",
            "our search",
            "solved",
        ]
        out += ["", f"### {SET_NAMES[t]}", "", *_table(head, rows)]
    head = ["paper's set", "orientations", "t full", "discovery rate", "t discovery"]
    rows = [
        [p[0], str(p[1]), f"{p[2]} s", f"{p[3]} %", f"{p[4]} s"]
        for k, p in PAPER_T5.items()
        if k in ORIENTATION_SETS
    ]
    return [*out, "", "### The paper (set not named)", "", *_table(head, rows)]


def _random_discovery(times: np.ndarray, ok: np.ndarray, rng: np.random.Generator, draws: int = 1000) -> str:
    """The mean time to the first success when the poses are tried in random order."""
    if not ok.any():
        return "never"
    spent = []
    for _ in range(draws):
        order = rng.permutation(len(times))
        first = int(np.argmax(ok[order]))
        spent.append(times[order][: first + 1].sum())
    return f"{np.mean(spent):.2f} s"


def table6(cells: PaperCells, results: Results) -> list[str]:
    sizes = cells.sizes
    what = {
        "CD1": lambda r: r["first"]["cd"],
        "IK1": lambda r: r["first"]["ik"],
        "RRT1": _motion("first"),
        "CD2": lambda r: r["later"]["cd"],
        "IK2": lambda r: r["later"]["ik"],
        "RRT2": _motion("later"),
        "grasps": lambda r: r["first"]["grasps"] + r["first"]["regrasp"],
        "SUM": lambda r: r["wall_s"],
    }
    solved = {"solved": lambda r: r["status"] == "solved"}
    out = [
        "## Table 6: time per process against grasp counts",
        "",
        f"Mean over {sizes.runs} seeds at {POSITIONS} assembly positions [s]. 1: the first step (with the "
        "pick-up of the base), 2: the later steps. CD: collision checks; IK; RRT: the motions "
        "(RRT-Connect, smoothing, straight moves); grasps: grasp synthesis and regrasps (the paper "
        "has no such row); SUM: the whole plan (wall).",
    ]
    for t in TASKS:
        per = {a: results.of(cells.grid[(t, a, POSITIONS)]) for a in sizes.approaches}
        head = ["process"] + [
            f"{a} approaches: {_grasp_label(results, cells.grid[(t, a, POSITIONS)], t)}"
            for a in sizes.approaches
        ]
        rows = [
            [label]
            + [
                f"{statistics.fmean(key(r) for r in per[a]):.3f}" if per[a] else "n/a"
                for a in sizes.approaches
            ]
            for label, key in what.items()
        ]
        rows += [
            [label] + [f"{sum(key(r) for r in per[a])}/{len(per[a])}" for a in sizes.approaches]
            for label, key in solved.items()
        ]
        out += ["", f"### {SET_NAMES[t]}", "", *_table(head, rows)]
    head = ["process"] + [f"{r} · {le}" for r, le in PAPER_GRASPS]
    rows = [[k, *(str(v) for v in vs)] for k, vs in PAPER_T6.items()]
    return [*out, "", "### The paper", "", *_table(head, rows)]


def write_paper(cells: PaperCells, results: Results, folder: Path, machine: str, how: str = "") -> list[Path]:
    """``paper.md``, ``paper.csv`` and (with matplotlib) the plots in ``folder``; ``how``: how the
    plans were run (workers, threads), said under the machine."""
    folder.mkdir(parents=True, exist_ok=True)
    md = folder / "paper.md"
    lines = [
        "# The paper's experiments, rerun",
        "",
        machine,
        "",
        *([how, ""] if how else []),
        "`dualasm bench paper` on `rings` (the paper's Set 1, 90 deg) and `blocks` (Set 2, 175 deg). "
        "The paper's settings: 4 assembly positions, 252 orientations (42 directions × 6 spins), "
        "selection order 2; `blocks` at 12 spins (at 6 its third block has no pose that works for "
        "both hands). Times are wall seconds inside the planner (imports and the first, untimed "
        "plan of each worker left out). The paper ran in Python 2.7 on an Intel Core i7-6500.",
        "",
    ]
    for table in (table2, table3, table4, table5, table6):
        lines += [*table(cells, results), ""]
    lines += ["## Where the paper disagrees with itself", "", INCONSISTENCIES]
    written = [md]
    for plot in _plots(cells, results, folder):
        lines.insert(
            lines.index("## Where the paper disagrees with itself"), f"![{plot.stem}]({plot.name})\n"
        )
        written.append(plot)
    md.write_text("\n".join(lines), encoding="utf-8")
    written.append(_write_csv(cells, results, folder / "paper.csv"))
    return written


def _write_csv(cells: PaperCells, results: Results, path: Path) -> Path:
    keys = (
        "task",
        "seed",
        "order",
        "approaches",
        "positions",
        "orientations",
        "spins",
        "reject_first",
        "first_pose",
    )
    with path.open("w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        processes = ("grasps", "regrasp", "cd", "ik", "rrt", "smooth", "linear")
        first, later = (f"{p}_first_s" for p in processes), (f"{p}_later_s" for p in processes)
        w.writerow(
            [*keys, "status", "wall_s", *first, *later, "poses_tried", "pairs_tried", "rounds", "reason"]
        )
        for cell in {c.key: c for c in cells.all()}.values():
            r = results.done.get(cell.key)
            if r is None:
                continue
            w.writerow(
                [cell.params[k] for k in keys]
                + [r["status"], f"{r['wall_s']:.4f}"]
                + [f"{r['first'][p]:.4f}" for p in processes]
                + [f"{r['later'][p]:.4f}" for p in processes]
                + [r["poses_tried"], r["pairs_tried"], r["rounds"], r["reason"]]
            )
    return path


def _plots(cells: PaperCells, results: Results, folder: Path) -> list[Path]:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return []
    sizes, out = cells.sizes, []
    fig, axes = plt.subplots(1, len(TASKS) + 1, figsize=(4.2 * (len(TASKS) + 1), 3.4))
    for ax, t in zip(axes, TASKS, strict=False):
        for n in sizes.positions:
            x, y = [], []
            for a in sizes.approaches:
                got = results.of(cells.grid[(t, a, n)])
                if got:
                    x.append(sum(list(got[0]["grasps"].values())[:2]))
                    y.append(statistics.fmean(r["wall_s"] for r in got))
            ax.plot(x, y, marker="o", label=f"{n} positions")
        ax.set(title=SET_NAMES[t], xlabel="grasps (base + first part)", ylabel="plan time [s]")
        ax.legend()
    ax = axes[-1]
    for n, row in PAPER_T4.items():
        pts = [(r + le, v) for (r, le), v in zip(PAPER_GRASPS, row, strict=True) if v]
        ax.plot(*zip(*pts, strict=True), marker="s", linestyle="--", label=f"{n} positions")
    ax.set(title="the paper (Table 4)", xlabel="grasps (right + left)", ylabel="plan time [s]")
    ax.legend()
    fig.tight_layout()
    out.append(folder / "paper-grasps.png")
    fig.savefig(out[-1], dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(5.5, 3.6))
    for t in TASKS:
        x, y = [], []
        for name in sizes.sets:
            n, forced = cells.forced[(t, name)]
            got = results.of(forced)
            if len(got) == len(forced) and n:
                x.append(n // max(sizes.set_positions, 1))
                y.append(100 * sum(r["status"] == "solved" for r in got) / n)
        ax.plot(*_by_x(x, y), marker="o", label=SET_NAMES[t])
    paper = [PAPER_T5[s] for s in ORIENTATION_SETS]
    ax.plot(
        *_by_x([p[1] for p in paper], [p[3] for p in paper]), marker="s", linestyle="--", label="the paper"
    )
    ax.set(
        xlabel="orientations", ylabel="discovery rate [%]", title="Table 5: discovery against orientations"
    )
    ax.legend()
    fig.tight_layout()
    out.append(folder / "paper-orientations.png")
    fig.savefig(out[-1], dpi=110)
    plt.close(fig)
    return out


def _by_x(x: list, y: list) -> tuple[list, list]:
    """The points of a line in the order of their x (the sets are not in order of size)."""
    order = sorted(range(len(x)), key=lambda i: x[i])
    return [x[i] for i in order], [y[i] for i in order]
