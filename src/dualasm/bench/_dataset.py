"""``dualasm bench dataset``: folders of CAD meshes taken through init, plan, check and verify,
each command in a process of its own (its wall time and peak memory its own), as a user runs
them; one row per assembly."""

from __future__ import annotations

import dataclasses
import json
import os
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from ..errors import DualasmError
from ..parts import MESH_SUFFIXES
from ._configs import DatasetBench


@dataclass
class DatasetRow:
    """How one assembly went."""

    name: str
    parts: int
    init_s: float | None = None
    plan_s: float | None = None
    peak_mib: float = 0.0
    """The largest peak resident memory of its commands [MiB]."""
    solved: bool = False
    check_ok: bool = False
    kept: int = 0
    judged: int = 0
    placed: int = 0
    failure: str = ""
    """The first command that did not succeed, and its last line."""


@dataclass(frozen=True)
class _Ran:
    status: int | None
    """Exit status (``None``: stopped at the timeout)."""
    wall_s: float
    peak_mib: float
    last_line: str


def _run(args: list[str], timeout: float, log: Path, cache: Path | None = None) -> _Ran:
    """``python -m dualasm ARGS`` in a process of its own, its output to ``log`` (``cache``: its
    cache folder instead of the user's): its exit status, wall time, peak resident memory (its
    own rusage) and the last line it wrote."""
    started = time.perf_counter()
    env = {**os.environ, "COLUMNS": "200"}  # one line per message in what it prints
    if cache is not None:
        env["DUALASM_CACHE"] = str(cache)
    with log.open("w") as out:
        proc = subprocess.Popen(
            [sys.executable, "-m", "dualasm", *args], stdout=out, stderr=subprocess.STDOUT, env=env
        )
        status, usage = _wait(proc, timeout)
    lines = [line.strip() for line in log.read_text(errors="replace").splitlines() if line.strip()]
    return _Ran(status, time.perf_counter() - started, usage.ru_maxrss / 1024, lines[-1] if lines else "")


def _wait(proc: subprocess.Popen, timeout: float):
    """The exit status of ``proc`` (``None``: killed at ``timeout`` [s]) and its rusage."""
    deadline = time.perf_counter() + timeout
    while True:
        pid, code, usage = os.wait4(proc.pid, os.WNOHANG)
        if pid:
            proc.returncode = os.waitstatus_to_exitcode(code)  # reaped here: Popen must not wait again
            return proc.returncode, usage
        if time.perf_counter() > deadline:
            proc.kill()
            _, code, usage = os.wait4(proc.pid, 0)
            proc.returncode = os.waitstatus_to_exitcode(code)
            return None, usage
        time.sleep(0.05)


def _meshes(folder: Path) -> list[Path]:
    return sorted(f for f in folder.iterdir() if f.suffix.lower() in MESH_SUFFIXES)


def assemblies(folder: str | Path, only: str | None = None) -> list[Path]:
    """The subfolders of ``folder`` that hold meshes, by name (``only``: those named)."""
    root = Path(folder)
    if not str(folder):
        raise DualasmError("--folder: not given; expected a folder of assemblies (each subfolder one)")
    if not root.is_dir():
        raise DualasmError(f"--folder {folder}: not a folder; expected a folder of assemblies")
    found = sorted(p for p in root.iterdir() if p.is_dir() and _meshes(p))
    if only:
        wanted = [n.strip() for n in only.split(",") if n.strip()]
        missing = sorted(set(wanted) - {p.name for p in found})
        if missing:
            raise DualasmError(f"--only {only}: no assembly {', '.join(missing)} in {folder}")
        found = [p for p in found if p.name in wanted]
    if not found:
        raise DualasmError(f"--folder {folder}: no subfolder holds meshes (STL, OBJ or PLY)")
    return found


def bench_dataset(
    config: DatasetBench, work: Path, progress: Callable[[DatasetRow], None] | None = None
) -> list[DatasetRow]:
    """Each assembly of ``config.folder`` through init, plan, check and verify, its files in
    ``work``: one after the other, or ``config.workers`` at once in local processes, or as Ray
    tasks on the cluster at ``config.ray`` (its nodes must see the folder and ``work`` at the
    same paths); with ``config.cold``, each assembly's commands with an empty cache of their own
    (``work/NAME/cache``), as on a first run. The rows in the assemblies' order; ``progress``
    hears each as it ends."""
    from ._sweep import Cell, Results, run_sweep

    said = progress or (lambda _row: None)
    sources = assemblies(config.folder, config.only)
    seed, timeout, cold = config.seed, config.timeout, config.cold
    if config.workers == 1 and config.ray is None:
        rows = []
        for source in sources:
            rows.append(_one(source, work / source.name, seed, timeout, cold))
            said(rows[-1])
        return rows
    cells = [
        Cell(
            f"{__name__}:assembly_cell",
            {
                "source": str(s.resolve()),
                "work": str((work / s.name).resolve()),
                "seed": seed,
                "timeout": timeout,
                "cold": cold,
            },
        )
        for s in sources
    ]
    results = run_sweep(
        cells,
        Results(work / "rows.jsonl"),
        workers=config.workers,
        ray_address=config.ray,
        progress=lambda _cell, row: said(DatasetRow(**row)),
    )
    return [DatasetRow(**row) for row in results.of(cells)]


def assembly_cell(source: str, work: str, seed: int, timeout: float, cold: bool = False) -> dict:
    """One assembly's row (a sweep cell: in a worker process or a Ray task)."""
    return dataclasses.asdict(_one(Path(source), Path(work), seed, timeout, cold))


def _one(source: Path, work: Path, seed: int, timeout: float, cold: bool = False) -> DatasetRow:
    row = DatasetRow(source.name, len(_meshes(source)))
    work.mkdir(parents=True, exist_ok=True)
    task, bundle = work / "task.toml", work / "bundle"
    steps = [
        ("init", ["init", str(source), "--out", str(task), "--force"]),
        ("plan", ["plan", str(task), "--out", str(bundle), "--seed", str(seed), "--force"]),
        ("check", ["check", str(bundle)]),
        ("verify", ["verify", str(bundle)]),
    ]
    for what, args in steps:
        if what != "init" and not (task.is_file() if what == "plan" else (bundle / "plan.json").is_file()):
            break
        ran = _run(args, timeout, work / f"{what}.log", work / "cache" if cold else None)
        row.peak_mib = max(row.peak_mib, ran.peak_mib)
        if what in ("init", "plan"):
            setattr(row, f"{what}_s", ran.wall_s)
        _record(row, what, ran, bundle)
        if ran.status != 0 and not row.failure:
            row.failure = f"{what}: " + _why(ran, timeout, task if what == "init" else None)
    return row


def _why(ran: _Ran, timeout: float, task: Path | None) -> str:
    """Why a command did not succeed: a timeout, the task file's first line when `init` wrote
    one that does not plan, a signal that killed it, else the command's last line."""
    if ran.status is None:
        return f"stopped after {timeout:g} s"
    if task is not None and task.is_file():
        first = task.read_text().splitlines()[0]
        if first.startswith("# None of"):
            return first.removeprefix("# ")
    if ran.status < 0:
        return f"killed by signal {-ran.status}" + (f" after: {ran.last_line}" if ran.last_line else "")
    return ran.last_line or f"exit {ran.status}, nothing printed"


def _record(row: DatasetRow, what: str, ran: _Ran, bundle: Path) -> None:
    """What command ``what`` tells of the assembly."""
    if what == "plan" and (bundle / "plan.json").is_file():
        row.solved = json.loads((bundle / "plan.json").read_text()).get("status") == "solved"
    elif what == "check":
        row.check_ok = ran.status == 0
    elif what == "verify" and (bundle / "verify.json").is_file():
        seats = json.loads((bundle / "verify.json").read_text())["seats"]
        row.placed = len(seats)
        row.judged = sum(s["status"] != "unverifiable" for s in seats)
        row.kept = sum(s["status"] == "seated" for s in seats)


def dataset_table(rows: list[DatasetRow]) -> str:
    """The rows as a Markdown table."""

    def s(x: float | None) -> str:
        return "-" if x is None else f"{x:.0f}"

    lines = [
        "| assembly | parts | init [s] | plan [s] | peak [MiB] | solved | check "
        "| seats kept / judged / placed | first failure |",
        "|---|---:|---:|---:|---:|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r.name} | {r.parts} | {s(r.init_s)} | {s(r.plan_s)} | {r.peak_mib:.0f} | "
            f"{'yes' if r.solved else 'no'} | {'ok' if r.check_ok else '-'} | "
            f"{r.kept} / {r.judged} / {r.placed} | {r.failure.replace('|', '/') or '-'} |"
        )
    return "\n".join(lines) + "\n"
