"""How many threads the compiled kernels use: on a machine where other processes keep cores
busy, a parallel kernel's threads wait for each other behind them (measured here: `blocks`
planned in a median 9.0 s with two busy processes on two cores, 3.8 s on one thread, 1.6 s on
a quiet machine with both). The count changes only the speed, never a result."""

from __future__ import annotations

import logging
import time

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
