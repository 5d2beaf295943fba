"""The first plan after installing compiles the collision kernel in a second process; later
runs find it cached and start none."""

from dualasm import warmup
from dualasm.collision import FastChecker, compile_kernels


def test_the_kernel_is_known_cached_once_it_has_run(nextage, model):
    compile_kernels(FastChecker(nextage, model))  # both forms compiled and cached, or loaded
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
    assert list(tmp_path.rglob("_fast._free_batch-*.nbc"))  # the parallel loop, for the runs after


def test_both_forms_of_the_collision_kernel_give_the_same_answers(nextage, model, monkeypatch):
    import numpy as np

    from dualasm.collision import _fast

    q = nextage.sample(500, np.random.default_rng(5))
    checker = FastChecker(nextage, model)
    answers = []
    for parallel in (True, False):
        monkeypatch.setattr(_fast, "_parallel_cached", lambda parallel=parallel: parallel)
        answers.append(checker.collision_free(q))
    assert np.array_equal(*answers)
    assert 0 < answers[0].sum() < len(q)  # some free, some not
