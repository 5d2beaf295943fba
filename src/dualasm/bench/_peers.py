"""``dualasm bench peers``: in one run, the same work done by dualasm and by the library a user
would otherwise pick, with the same inputs and validity functions: forward kinematics and IK
against pinocchio, collision checking against coal (one exact query per configuration), and
RRT-Connect against OMPL's RRTConnect and BiTRRT (where the installed OMPL has it; the ompl 2.0
wheel does not) on held-part queries. Each measurement is
repeated; the table gives medians over the repeats, their spread (lowest to highest) and the
ratio of the medians."""

from __future__ import annotations

import csv
import statistics
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..motion import RrtConfig, ompl_has
from ..robot import Robot
from ._cd import bench_cd
from ._fk import bench_fk
from ._ik import bench_ik
from ._queries import Queries, held_queries
from ._rrt import run_queries


@dataclass(frozen=True)
class Sizes:
    """How much work each measurement does."""

    fk_configs: int
    ik_targets: int
    ik_reference: int
    cd_configs: int
    cd_exact: int
    rrt_queries: int

    @classmethod
    def of(cls, quick: bool) -> Sizes:
        return cls(1000, 200, 20, 2000, 200, 3) if quick else cls(10_000, 1000, 100, 20_000, 2000, 20)


@dataclass
class PeerRow:
    """One comparison, each repeat's figure of ours and of the peer's."""

    stage: str
    unit: str
    peer_name: str
    ours: list[float]
    peer: list[float]
    note: str = ""
    faster_is_higher: bool = True
    """Rates: higher is better; times: lower is."""

    @property
    def ratio(self) -> float:
        """How many times faster dualasm is than the peer (of the medians)."""
        ours, peer = statistics.median(self.ours), statistics.median(self.peer)
        return ours / peer if self.faster_is_higher else peer / ours


def number(v: float) -> str:
    """A figure as a table shows it: thousands separated, three digits when small."""
    return f"{v:,.0f}" if abs(v) >= 100 else f"{v:.3g}"


def _spread(values: list[float]) -> str:
    return f"{number(min(values))}–{number(max(values))}"


def _rrt_times(queries: Queries, planner: str, seed: int, time_limit: float) -> tuple[float, float]:
    """The median time [ms] of the solved queries, and the share solved."""
    backend = "ours" if planner == "dualasm" else "ompl"
    ok, seconds = run_queries(queries, backend, RrtConfig(time_limit=time_limit), seed, planner)
    return (float(np.median(seconds[ok])) * 1e3 if ok.any() else float("nan")), float(ok.mean())


def bench_peers(
    robot: Robot,
    *,
    repeats: int = 3,
    quick: bool = False,
    seed: int = 0,
    task: str = "rings",
    progress: Callable[[str], None] | None = None,
) -> list[PeerRow]:
    """Every peer comparison, each repeated ``repeats`` times with seeds ``seed``, ``seed + 1``, …"""
    size = Sizes.of(quick)
    say = progress or (lambda _text: None)
    rows: dict[tuple[str, str], PeerRow] = {}  # in the order of the table

    def add(stage: str, unit: str, peer_name: str, ours: float, peer: float, note: str, higher=True):
        r = rows.setdefault((stage, peer_name), PeerRow(stage, unit, peer_name, [], [], note, higher))
        r.ours.append(ours)
        r.peer.append(peer)
        r.note = note  # the last repeat's

    for k in range(repeats):
        s = seed + k
        say(f"forward kinematics (repeat {k + 1} of {repeats})")
        fk = bench_fk(robot, size.fk_configs, 3, s)
        note = f"max difference {fk.max_error:.1e}"
        add("FK, every link's pose", "configurations/s", "pinocchio loop", fk.ours, fk.pinocchio, note)
        say(f"inverse kinematics (repeat {k + 1} of {repeats})")
        ik = bench_ik(robot, size.ik_targets, 3, s, size.ik_reference)
        left = ik["left"]
        note = f"success {left.ours_success:.0%} vs {left.pinocchio_success:.0%}"
        add("IK, left arm", "solves/s", "pinocchio loop (DLS)", left.ours, left.pinocchio, note)
        say(f"collision checking (repeat {k + 1} of {repeats})")
        cd = bench_cd(robot, task, size.cd_configs, size.cd_exact, 3, s)
        note = f"false negatives {cd.false_negatives}"
        add("collision, robot + scene", "configurations/s", "coal, exact", cd.fast, cd.exact, note)
        for gravity in (False, True):
            queries = held_queries(task, size.rrt_queries, s, gravity=gravity)
            ours, solved = _rrt_times(queries, "dualasm", s, 2.0)
            stage = f"RRT-Connect, held part{', gravity' if gravity else ''}"
            for planner in [p for p in ("RRTConnect", "BiTRRT") if ompl_has(p)]:
                say(f"RRT-Connect vs OMPL's {planner}, {'with' if gravity else 'without'} gravity")
                peer, peer_solved = _rrt_times(queries, planner, s, 2.0)
                note = f"solved {solved:.0%} vs {peer_solved:.0%}"
                add(stage, "ms per solved query", f"OMPL {planner}", ours, peer, note, higher=False)
    return list(rows.values())


def write_peers(rows: list[PeerRow], folder: Path, machine: str) -> tuple[Path, Path]:
    """``peers.md`` (a table, the machine above it) and ``peers.csv`` (every repeat) in ``folder``."""
    folder.mkdir(parents=True, exist_ok=True)
    md, table = folder / "peers.md", folder / "peers.csv"
    lines = [
        "# dualasm against its peers",
        "",
        machine,
        "",
        "| stage | unit | dualasm (median) | spread | peer | peer (median) | spread | dualasm faster by "
        "| note |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r.stage} | {r.unit} | {number(statistics.median(r.ours))} | {_spread(r.ours)} | "
            f"{r.peer_name} | {number(statistics.median(r.peer))} | {_spread(r.peer)} | {r.ratio:.1f} x | "
            f"{r.note.replace('|', '/')} |"
        )
    md.write_text("\n".join(lines) + "\n", encoding="utf-8")
    with table.open("w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(["stage", "unit", "repeat", "dualasm", "peer", "peer_value"])
        for r in rows:
            for k, (a, b) in enumerate(zip(r.ours, r.peer, strict=True)):
                w.writerow([r.stage, r.unit, k, a, r.peer_name, b])
    return md, table
