"""The first plan after installing compiles the collision kernel in a second process; later
runs find it cached and start none."""

from dualasm import warmup
from dualasm.collision import FastChecker


def test_the_kernel_is_known_cached_once_it_has_run(nextage, model):
    FastChecker(nextage, model).collision_free(nextage.home[None])  # compiled and cached, or loaded
    assert warmup.collision_kernel_cached()
    assert warmup.start("nextage") is None  # nothing to do: no process


def test_the_background_process_compiles_the_kernel_into_the_cache(monkeypatch, tmp_path):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))  # an empty cache, as on a fresh install
    monkeypatch.setattr(warmup, "collision_kernel_cached", lambda: False)
    process = warmup.start("nextage")
    assert process is not None
    assert process.wait(timeout=300) == 0
    assert list(tmp_path.rglob("_fast._free_kernel-*.nbi"))
    assert list(tmp_path.rglob("_fast._free_kernel-*.nbc"))


def test_a_compilation_still_running_when_the_plan_ends_is_stopped():
    import subprocess
    import sys

    process = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    with warmup.finished(process):
        assert process.poll() is None  # still running while the plan runs
    assert process.poll() is not None  # stopped when it ended
    with warmup.finished(None):  # nothing was started: nothing to stop
        pass
