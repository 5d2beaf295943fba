"""Sweeps of independent cells, resumable: a cell is a function named by ``module:function``
called with keyword parameters; it runs in a local process pool (by default) or on a Ray
cluster (``ray_address``), and its result is appended to a JSON-lines file the moment it
arrives. A sweep started again reads that file first and runs only the cells it lacks, so an
interrupted sweep loses at most the cells that were running."""

from __future__ import annotations

import importlib
import json
import logging
import os
from collections.abc import Callable, Iterable
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from multiprocessing import get_context
from pathlib import Path

from ..errors import DualasmError

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Cell:
    """One unit of a sweep: ``fn`` (``module:function``) called with ``params`` (JSON values)."""

    fn: str
    params: dict = field(hash=False)

    @property
    def key(self) -> str:
        """The cell's identity in the results file: its function and every parameter."""
        return json.dumps({"fn": self.fn, **self.params}, sort_keys=True, separators=(",", ":"))


def run_cell(fn: str, params: dict, threads: int = 0) -> dict:
    """Call ``fn`` with ``params`` (in a worker): the cell's result, a JSON-able dict.
    ``threads`` > 0 caps the compiled kernels' threads (workers sharing a machine)."""
    if threads > 0:
        import numba
        from numba.core import config

        numba.set_num_threads(min(threads, int(config.NUMBA_NUM_THREADS)))  # pyright: ignore[reportAttributeAccessIssue]
    module, name = fn.split(":")
    return getattr(importlib.import_module(module), name)(**params)


class Results:
    """The results file of a sweep: one ``{"key", "result"}`` line per finished cell."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.done: dict[str, dict] = {}
        text = path.read_text(encoding="utf-8") if path.exists() else ""
        self._torn = bool(text) and not text.endswith("\n")  # the next line must not join it
        if text:
            for n, line in enumerate(text.splitlines(), start=1):
                try:
                    row = json.loads(line)
                    self.done[row["key"]] = row["result"]
                except (json.JSONDecodeError, KeyError, TypeError):
                    # a line cut short when a sweep was killed mid-write: that cell runs again
                    log.warning("%s line %d: not a finished cell, ignored", path, n)

    def add(self, cell: Cell, result: dict) -> None:
        self.done[cell.key] = result
        self.path.parent.mkdir(parents=True, exist_ok=True)
        with self.path.open("a", encoding="utf-8") as f:
            line = json.dumps({"key": cell.key, "result": result}, allow_nan=True) + "\n"
            f.write("\n" + line if self._torn else line)
            self._torn = False
            f.flush()
            os.fsync(f.fileno())

    def __getitem__(self, cell: Cell) -> dict:
        return self.done[cell.key]

    def of(self, cells: Iterable[Cell]) -> list[dict]:
        """The results of those of ``cells`` that have finished, in their order."""
        return [self.done[c.key] for c in cells if c.key in self.done]


Progress = Callable[[Cell, dict], None]


def run_sweep(
    cells: Iterable[Cell],
    results: Results,
    *,
    workers: int = 1,
    ray_address: str | None = None,
    progress: Progress | None = None,
) -> Results:
    """Run every cell ``results`` lacks (each once, duplicates dropped), ``workers`` at a time in
    local processes, or as Ray tasks on the cluster at ``ray_address``; ``progress(cell,
    result)`` hears each one finish. A cell that raises stops the sweep (the finished ones
    stay in the file) with an error naming it."""
    todo = list({c.key: c for c in cells if c.key not in results.done}.values())
    said = progress or (lambda _c, _r: None)
    if not todo:
        return results
    if ray_address is not None:
        _on_ray(todo, results, ray_address, said)
    else:
        _in_pool(todo, results, workers, said)
    return results


def _failed(cell: Cell, error: BaseException) -> DualasmError:
    return DualasmError(f"sweep cell {cell.key} failed: {type(error).__name__}: {error}")


def threads_per_worker(workers: int) -> int:
    """The compiled kernels' threads of each of ``workers`` local processes: the cores shared."""
    return max(1, (os.cpu_count() or 1) // workers)


def _in_pool(todo: list[Cell], results: Results, workers: int, said: Progress) -> None:
    threads = threads_per_worker(workers)
    # spawned, not forked: a worker starts clean of this process's threads and kernel state
    with ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn")) as pool:
        running: dict[Future, Cell] = {pool.submit(run_cell, c.fn, c.params, threads): c for c in todo}
        try:
            while running:
                finished, _ = wait(running, return_when=FIRST_COMPLETED)
                for f in finished:
                    cell = running.pop(f)
                    error = f.exception()
                    if error is not None:
                        raise _failed(cell, error) from error
                    results.add(cell, f.result())
                    said(cell, results[cell])
        finally:
            for f in running:
                f.cancel()


def _on_ray(todo: list[Cell], results: Results, address: str, said: Progress) -> None:
    try:
        import ray
    except ImportError:
        raise DualasmError("--ray needs Ray: pip install 'dualasm[ray]'") from None
    started = not ray.is_initialized()
    if started:
        try:
            ray.init(address=None if address == "local" else address, log_to_driver=False)  # local: a new one
        except ConnectionError as e:
            raise DualasmError(f"--ray {address}: no Ray cluster answers there ({e})") from None
    remote = ray.remote(num_cpus=1)(run_cell)
    try:
        running = {remote.remote(c.fn, c.params, 1): c for c in todo}  # pyright: ignore[reportCallIssue]
        while running:
            finished, _ = ray.wait(list(running), num_returns=1)
            for ref in finished:
                cell = running.pop(ref)
                try:
                    result = ray.get(ref)
                except Exception as e:  # a RayTaskError wraps the cell's own exception
                    for r in running:
                        ray.cancel(r)
                    raise _failed(cell, e) from e
                results.add(cell, result)
                said(cell, result)
    finally:
        if started:
            ray.shutdown()
