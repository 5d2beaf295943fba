"""The kernels' thread count follows the load: the cores other processes leave free, at least
one; it changes the speed only, never the plan."""

import numba
import pytest

from dualasm import threads


@pytest.mark.parametrize(
    ("cores", "busy", "expected"), [(2, 0, 2), (2, 1, 1), (2, 2, 1), (8, 3, 5), (4, None, 4), (4, -1, 4)]
)
def test_threads_are_the_cores_left(cores, busy, expected):
    assert threads.threads_for(cores, busy) == expected


def test_the_run_queue_is_read_from_proc(monkeypatch):
    import io
    from pathlib import Path

    if Path("/proc/loadavg").exists():
        busy = threads.others_running()
        assert isinstance(busy, int) and busy >= 0
    # four running tasks, this reader among them: three others
    monkeypatch.setattr(
        threads, "open", lambda *a, **k: io.StringIO("0.52 0.40 0.31 4/213 9876\n"), raising=False
    )
    monkeypatch.setattr(threads, "SAMPLE_GAP_S", 0.0)
    assert threads.others_running() == 3
    monkeypatch.setattr(threads, "open", lambda *a, **k: io.StringIO("garbage"), raising=False)
    assert threads.others_running() is None


def test_fitting_to_the_load_sets_the_kernels_threads(monkeypatch):
    before = numba.get_num_threads()
    try:
        monkeypatch.setattr(threads, "others_running", lambda: 99)
        assert threads.fit_to_load() == 1 and numba.get_num_threads() == 1
        monkeypatch.setattr(threads, "others_running", lambda: 0)
        assert threads.fit_to_load() == numba.config.NUMBA_NUM_THREADS == numba.get_num_threads()
    finally:
        numba.set_num_threads(before)


def test_the_plan_is_the_same_on_one_thread(nextage):
    from dualasm.planner import plan_task
    from dualasm.task import load_task

    task = load_task("rings")
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = plan_task(task, nextage, seed=1).digest()
        numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
        every = plan_task(task, nextage, seed=1).digest()
    finally:
        numba.set_num_threads(before)
    assert one == every


@pytest.mark.parametrize(("n", "least"), [(0, 1), (1, 1), (7, 1), (1000, 1), (1000, 256), (100, 256)])
def test_a_batch_is_split_into_chunks_that_cover_it_once(n, least):
    import threading

    seen, names = [], set()

    def kernel(tag, start, stop):
        assert tag == "args come first"
        seen.append((start, stop))
        names.add(threading.current_thread().name)

    threads.run_chunked(kernel, n, "args come first", least=least)
    items = sorted(i for start, stop in seen for i in range(start, stop))
    assert items == list(range(n))
    assert all(stop > start for start, stop in seen) or n == 0
    assert len(names) <= max(1, min(numba.get_num_threads(), n // least))
    if n // least < 2:  # one thread's worth: run where it was called, in one piece
        assert names <= {threading.current_thread().name} and len(seen) <= 1


def test_a_kernel_error_reaches_the_caller():
    def kernel(start, stop):
        if start > 0:
            raise ValueError("chunk failed")

    with pytest.raises(ValueError, match="chunk failed"):
        threads.run_chunked(kernel, 1000)


def test_chunked_kernels_give_the_same_numbers_on_any_thread_count(nextage):
    import numpy as np

    from dualasm.collision import FastChecker, SphereModel
    from dualasm.robot import solve_ik

    q = nextage.sample(3000, np.random.default_rng(3))
    checker = FastChecker(nextage, SphereModel.for_robot(nextage))
    targets = nextage.tcp(q[:200], "right")
    before = numba.get_num_threads()
    runs = []
    try:
        for n in (1, numba.config.NUMBA_NUM_THREADS):
            numba.set_num_threads(n)
            ik = solve_ik(nextage, "right", targets, rng=np.random.default_rng(0))
            runs.append((nextage.fk(q), checker.collision_free(q), ik.q, ik.attempts))
    finally:
        numba.set_num_threads(before)
    for one, every in zip(*runs, strict=True):
        assert np.array_equal(one, every)
    assert 0 < runs[0][1].sum() < len(q)  # some configurations collide, some are free
