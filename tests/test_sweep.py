"""Sweeps (`bench paper`'s engine): every cell runs once, a sweep started again runs only what
the results file lacks (a line cut short by a kill included), a failing cell stops the sweep
with its name, and a Ray cluster gives the same results as the local pool."""

import json
import os
import socket
import subprocess
import sys
from pathlib import Path

import pytest

from dualasm.bench._paper import plan_of
from dualasm.bench._sweep import Cell, Results, run_sweep
from dualasm.errors import DualasmError


def cells(n: int) -> list[Cell]:  # dict(**params) returns its parameters: real work, no stub
    return [Cell("builtins:dict", {"i": i, "square": i * i}) for i in range(n)]


def test_a_sweep_started_again_runs_only_the_cells_it_lacks(tmp_path):
    store = tmp_path / "cells.jsonl"
    first = []
    run_sweep(cells(3), Results(store), workers=2, progress=lambda c, r: first.append(c.key))
    assert sorted(first) == sorted(c.key for c in cells(3))
    with store.open("a", encoding="utf-8") as f:  # killed while writing a fourth line
        f.write('{"key": ' + json.dumps(cells(4)[3].key)[:10])
    again = []
    results = run_sweep(cells(6), Results(store), workers=2, progress=lambda c, r: again.append(c.key))
    assert sorted(again) == sorted(c.key for c in cells(6)[3:])
    assert all(results[c] == c.params for c in cells(6))
    assert len(Results(store).done) == 6
    third = []
    run_sweep(cells(6) + cells(6), Results(store), progress=lambda c, r: third.append(c))
    assert third == []


def test_a_failing_cell_stops_the_sweep_and_is_named(tmp_path):
    store = tmp_path / "cells.jsonl"
    bad = Cell("builtins:int", {"x": "not a number"})  # int() takes no keyword x: raises TypeError
    with pytest.raises(DualasmError, match=r"sweep cell .*builtins:int.* failed: TypeError"):
        run_sweep([bad], Results(store))
    assert not Results(store).done


def test_the_same_plan_asked_for_by_two_tables_is_one_cell():
    assert plan_of("rings", 0).key == plan_of("rings", 0, order=2, positions=4).key
    assert plan_of("rings", 0).key != plan_of("rings", 0, order=1).key


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


#: The driver of the Ray test, in a process of its own: Ray reads its settings when imported.
RAY_DRIVER = """
import json, sys
from pathlib import Path
from dualasm.bench._paper import plan_of
from dualasm.bench._sweep import Cell, Results, run_sweep
address, store = sys.argv[1], Path(sys.argv[2])
work = [Cell("builtins:dict", {"i": i, "square": i * i}) for i in range(4)]
work.append(plan_of("rings", 0, first_pose=0))
results = run_sweep(work, Results(store), ray_address=address)
print(json.dumps(sorted(results.done)))
"""


def test_a_ray_cluster_runs_the_cells_as_the_local_pool_does(tmp_path):
    pytest.importorskip("ray")
    ray_cli = Path(sys.executable).parent / "ray"
    port = _free_port()
    env = {**os.environ, "RAY_AUTH_MODE": "disabled"}  # a local test cluster: no token to share
    start = [ray_cli, "start", "--head", f"--port={port}", "--num-cpus=2", "--disable-usage-stats"]
    started = subprocess.run(
        [*start, "--include-dashboard=false"],
        env=env,
        check=False,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert started.returncode == 0, started.stderr
    try:  # a real plan (a Ray worker imports dualasm and plans) and the cheap cells
        driver = subprocess.run(
            [sys.executable, "-c", RAY_DRIVER, f"127.0.0.1:{port}", str(tmp_path / "ray.jsonl")],
            env=env,
            check=False,
            capture_output=True,
            text=True,
            timeout=600,
        )
    finally:
        subprocess.run([ray_cli, "stop", "--force"], check=False, env=env, capture_output=True, timeout=120)
    assert driver.returncode == 0, driver.stderr[-2000:]
    work = [*cells(4), plan_of("rings", 0, first_pose=0)]
    assert json.loads(driver.stdout.strip().splitlines()[-1]) == sorted(c.key for c in work)
    on_ray = Results(tmp_path / "ray.jsonl")
    local = run_sweep(work, Results(tmp_path / "local.jsonl"), workers=2)
    for c in work[:4]:
        assert on_ray[c] == local[c] == c.params
    plan_ray, plan_local = on_ray[work[4]], local[work[4]]
    assert plan_ray["status"] == plan_local["status"] and plan_ray["reason"] == plan_local["reason"]
    assert plan_ray["poses_tried"] == plan_local["poses_tried"]
