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


def test_the_run_queue_is_read_from_proc():
    busy = threads.others_running()
    assert busy is None or busy >= 0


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
