"""How many threads the compiled kernels use: on a machine where other processes keep cores
busy, a parallel kernel's threads wait for each other behind them (measured here: `blocks`
planned in a median 9.0 s with two busy processes on two cores, 3.8 s on one thread, 1.6 s on
a quiet machine with both). The count changes only the speed, never a result."""

from __future__ import annotations

import functools
import logging
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor, wait

log = logging.getLogger(__name__)

#: Samples of the run queue taken, this far apart [s]; their median counts.
SAMPLES = 5
SAMPLE_GAP_S = 0.005


def others_running() -> int | None:
    """How many tasks besides this one are running or ready to run now (the median of a few
    readings of ``/proc/loadavg``); ``None`` where that file does not exist."""
    counts = []
    for k in range(SAMPLES):
        try:
            with open("/proc/loadavg", encoding="ascii") as f:
                running = int(f.read().split()[3].split("/")[0])
        except (OSError, ValueError, IndexError):
            return None
        counts.append(running - 1)  # this reader is one of them
        if k + 1 < SAMPLES:
            time.sleep(SAMPLE_GAP_S)
    return sorted(counts)[len(counts) // 2]


def threads_for(cores: int, busy: int | None) -> int:
    """The threads to use on ``cores`` with ``busy`` other runnable tasks: the cores left, at
    least one (all of them when the load is unknown)."""
    return cores if busy is None else max(1, min(cores, cores - busy))


def fit_to_load() -> int:
    """Set the compiled kernels' thread count to the cores other processes leave free now;
    returns it. Call it before a long computation (``dualasm plan`` and ``bench plan`` do)."""
    import numba
    from numba.core import config

    cores = int(config.NUMBA_NUM_THREADS)  # pyright: ignore[reportAttributeAccessIssue]  # the pool size
    busy = others_running()
    n = threads_for(cores, busy)
    numba.set_num_threads(n)
    log.info("kernels on %d of %d threads (%s other tasks running)", n, cores, busy)
    return n


@functools.cache
def _pool() -> ThreadPoolExecutor:
    """The threads beside the caller's (made once, at the first batch that needs them)."""
    from numba.core import config

    cores = int(config.NUMBA_NUM_THREADS)  # pyright: ignore[reportAttributeAccessIssue]  # the pool size
    return ThreadPoolExecutor(max_workers=max(1, cores - 1), thread_name_prefix="dualasm-kernel")


def run_chunked(kernel: Callable[..., None], n: int, *args: object, least: int = 1, chunks: int = 1) -> None:
    """Run ``kernel(*args, start, stop)`` over the items ``0 .. n - 1`` of a batch, in chunks, on
    as many threads as the compiled kernels use (:func:`fit_to_load`), each thread given at least
    ``least`` items (fewer threads for a small batch of cheap items), in ``chunks`` calls one
    after another (more where items differ in cost, so the threads stay equally busy to the end).
    Handing work to a thread costs about 0.1 ms: for many small batches of items that cost
    microseconds, a ``parallel=True`` loop starts its threads faster. ``kernel`` is compiled with
    ``nogil=True`` and writes item ``i``'s result to its own place, so the split changes only the
    speed, never a result. A serial kernel compiles in about half the time a ``parallel=True``
    one takes (measured: the collision kernel 6.4 s against 12.3 s), and the first plan after
    installing waits for that."""
    import numba

    lanes = min(int(numba.get_num_threads()), n // max(1, least))
    if lanes <= 1:
        kernel(*args, 0, n)
        return
    size = max(least, -(-n // (lanes * chunks)))
    starts = iter(range(0, n, size))  # shared: each lane takes the next chunk (next() holds the GIL)

    def lane() -> None:
        for start in starts:
            kernel(*args, start, min(start + size, n))

    others = [_pool().submit(lane) for _ in range(lanes - 1)]
    try:
        lane()
    finally:  # never return (or raise) while another thread still writes the results
        wait(others)
    for f in others:
        f.result()
