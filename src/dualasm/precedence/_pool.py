"""The sweeps of a blocking graph shared with worker processes (coal keeps Python's lock while it
measures, so threads would take turns): the sweeps cut into interleaved chunks, queued for the
workers, and taken from the back of the queue by this process too, until none is left. Each
sweep is computed alone, so the travel found is the same with any number of workers."""

from __future__ import annotations

import logging
import multiprocessing
import os
from collections import deque
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from typing import TypeVar

import numpy as np
import trimesh

from ..threads import others_running, threads_for

M = TypeVar("M")
#: One sweep: (moving part, still part, unit direction, length [m], inset [m]).
Sweep = tuple[int, int, np.ndarray, float, float]
#: Fewer sweeps than this are not worth starting a process for (about a second to start).
LEAST_SWEEPS = 200
#: Chunks per process: the sweeps of one pair differ in cost by 100x, so many small chunks.
CHUNKS_PER_PROCESS = 24

log = logging.getLogger(__name__)
_worker: dict[str, object] = {}  # a worker's meshes, made once as it starts


def processes_free() -> int:
    """The processes the sweeps may use: the cores other tasks leave free now (at least one)."""
    return threads_for(os.cpu_count() or 1, others_running())


def travels(
    meshes: Sequence[trimesh.Trimesh],
    sweeps: list[Sweep],
    run: Callable[[M, list[Sweep]], list[float]],
    make: Callable[[Sequence[trimesh.Trimesh]], M],
    processes: int = 1,
) -> list[float]:
    """``run(make(meshes), chunk)`` over every chunk of ``sweeps``, in ``processes`` processes
    (this one among them), in order. A worker is given chunks only once it has started (about a
    second), two at a time, so a small graph never waits for one; where no worker can start, or
    one dies, this process does its chunks."""
    if processes <= 1 or len(sweeps) < LEAST_SWEEPS:
        return run(make(meshes), sweeps)
    n = min(len(sweeps), CHUNKS_PER_PROCESS * processes)
    chunks = [sweeps[c::n] for c in range(n)]
    here = make(meshes)
    arrays = [(np.asarray(m.vertices), np.asarray(m.faces), np.asarray(m.vertex_normals)) for m in meshes]
    context = multiprocessing.get_context("spawn")  # never a fork of this process's threads
    try:
        pool = ProcessPoolExecutor(
            processes - 1, mp_context=context, initializer=_start, initargs=(arrays, make)
        )
    except (OSError, NotImplementedError) as exc:  # no semaphores here (a sandbox without /dev/shm)
        log.info("the sweeps in this process only: %s", exc)
        return run(here, sweeps)
    try:
        found, elsewhere = _shared(pool, processes - 1, chunks, lambda c: run(here, chunks[c]), run)
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
    log.info("%d sweeps in %d chunks: %d in %d more processes", len(sweeps), n, elsewhere, processes - 1)
    out = [0.0] * len(sweeps)
    for c, values in enumerate(found):
        out[c::n] = values
    return out


def _shared(pool: ProcessPoolExecutor, workers: int, chunks: list, local, run) -> tuple[list, int]:
    """Every chunk's values (``local(c)`` computes chunk ``c`` here), and how many the workers
    did: they take chunks from the front, this process from the back."""
    found: list = [None] * len(chunks)
    started = [pool.submit(_started) for _ in range(workers)]
    todo, sent, elsewhere, broken = deque(range(len(chunks))), {}, 0, False
    while todo:
        for future in [f for f in sent if f.done()]:
            c = sent.pop(future)
            try:
                found[c], elsewhere = future.result(), elsewhere + 1
            except BrokenProcessPool:  # a worker died (memory, a signal): its chunk is done here
                broken = True
                todo.append(c)
        broken = broken or any(f.done() and f.exception() is not None for f in started)
        ready = sum(f.done() and f.exception() is None for f in started)
        while not broken and todo and len(sent) < 2 * ready:
            c = todo.popleft()
            try:
                sent[pool.submit(_run_chunk, run, chunks[c])] = c
            except BrokenProcessPool:
                broken = True
                todo.appendleft(c)
        if todo:
            c = todo.pop()
            found[c] = local(c)
    for future, c in sent.items():
        try:
            found[c], elsewhere = future.result(), elsewhere + 1
        except BrokenProcessPool:
            found[c] = local(c)
    return found, elsewhere


def _started() -> bool:
    return True


def _start(arrays, make) -> None:
    _worker["meshes"] = make([trimesh.Trimesh(v, f, vertex_normals=vn, process=False) for v, f, vn in arrays])


def _run_chunk(run, chunk: list[Sweep]) -> list[float]:
    return run(_worker["meshes"], chunk)
