"""The directional blocking graph on products whose answers are known: a block resting on a
plate leaves upwards (a half-space of directions), a peg in a blind hole only along its axis;
the local contact test never blocks what the exact sweep finds free."""

import numpy as np
import pytest
import trimesh

from dualasm.precedence import Product, blocking_graph, candidate_directions
from dualasm.precedence._blocking import _Meshes, antipodes, sweep_blocked


def box(size, centre) -> trimesh.Trimesh:
    m = trimesh.creation.box(size)
    m.apply_translation(centre)
    return m


@pytest.fixture(scope="module")
def product() -> Product:
    plate = box((0.12, 0.08, 0.02), (0, 0, -0.01))  # top face at z = 0
    square_hole = box((0.0124, 0.0124, 0.016), (0.03, 0, -0.006))  # blind, 14 mm deep
    plate = trimesh.boolean.difference([plate, square_hole], engine="manifold")
    block = box((0.03, 0.03, 0.02), (-0.03, 0, 0.01))  # resting on the plate
    peg = box((0.012, 0.012, 0.04), (0.03, 0, 0.006))  # 14 mm in the square hole, 0.2 mm clearance
    meshes = (plate, block, peg)
    return Product(("plate", "block", "peg"), meshes, (), "m")


@pytest.fixture(scope="module")
def graph(product):
    return blocking_graph(product, sphere="icosphere1")


def test_a_block_on_a_plate_leaves_upwards(graph):
    free = graph.free(1, [0, 1])
    up = graph.directions[:, 2]
    assert free[np.argmax(up)]  # straight up
    assert not free[up < -0.1].any()  # never into the plate
    assert free[up > 0.1].all()  # anywhere above it
    assert graph.contacts[0, 1] and graph.contacts[1, 0]


def test_a_peg_in_a_hole_leaves_only_along_its_axis(graph):
    free = graph.free(2, [0, 2])
    assert graph.directions[free].round(6).tolist() == [[0.0, 0.0, 1.0]]
    # and the plate leaves the peg only downwards: the same pair seen from the other side
    assert graph.directions[graph.free(0, [0, 2])].round(6).tolist() == [[0.0, 0.0, -1.0]]


def test_parts_apart_do_not_block_each_other_except_in_the_way(graph):
    # the block and the peg do not touch; the peg lies in the block's way along +x only
    assert not graph.contacts[1, 2]
    blocked = graph.directions[graph.blocks[1, 2]]
    assert len(blocked) and np.all(blocked[:, 0] > 0)


def test_blocking_is_symmetric_under_negation(graph):
    anti = antipodes(graph.directions)
    assert np.array_equal(graph.blocks[0, 2], graph.blocks[2, 0, anti])


def test_the_local_test_blocks_nothing_the_sweep_finds_free(product, graph):
    meshes = _Meshes(product.meshes)
    dirs = graph.directions
    for i, j in ((1, 0), (2, 0), (0, 2)):
        swept = np.array([sweep_blocked(meshes, i, j, d) for d in dirs])
        assert np.array_equal(graph.blocks[i, j], swept), (i, j)


def test_candidates_are_unit_and_closed_under_negation():
    dirs = candidate_directions(np.array([[1.0, 1.0, 0.0]]), "icosphere1")
    assert np.allclose(np.linalg.norm(dirs, axis=1), 1.0)
    assert np.allclose(dirs[antipodes(dirs)], -dirs)
    assert np.isclose(dirs @ np.array([1, 1, 0]) / np.sqrt(2), 1.0).any()


def test_the_graph_is_computed_once_per_product(product, tmp_path, monkeypatch):
    from dualasm.precedence import _blocking

    monkeypatch.setenv("DUALASM_CACHE", str(tmp_path))
    first = blocking_graph(product, sphere="icosphere1")
    assert len(list(tmp_path.glob("blocking-*.npz"))) == 1
    real = _blocking._compute
    monkeypatch.setattr(_blocking, "_compute", lambda *a: pytest.fail("computed again"))
    again = blocking_graph(product, sphere="icosphere1")
    for field in ("directions", "blocks", "contacts"):
        assert np.array_equal(getattr(first, field), getattr(again, field))
    # another product (a part moved by 1 mm) is computed anew
    calls = []
    monkeypatch.setattr(_blocking, "_compute", lambda *a: calls.append(1) or real(*a))
    moved = product.meshes[1].copy()
    moved.apply_translation([0.001, 0.0, 0.0])
    other = Product(product.names, (product.meshes[0], moved, product.meshes[2]), (), "m")
    blocking_graph(other, sphere="icosphere1")
    assert calls == [1]


def test_the_swept_box_prefilter_agrees_with_sampling_the_sweep():
    from dualasm.precedence._blocking import _clear_lengths, _swept_boxes_meet

    rng = np.random.default_rng(0)
    dirs = candidate_directions(None, "icosphere1")
    for _ in range(20):
        lo_m, lo_s = rng.uniform(-0.05, 0.05, (2, 3))
        bm = np.array([lo_m, lo_m + rng.uniform(0.005, 0.04, 3)])
        bs = np.array([lo_s, lo_s + rng.uniform(0.005, 0.04, 3)])
        lengths = _clear_lengths(bm, bs, dirs)
        meets = _swept_boxes_meet(bm, bs, dirs, lengths)
        for k, d in enumerate(dirs):
            s = np.linspace(0.0, max(lengths[k], 0.0), 400)[:, None]
            moved_lo, moved_hi = bm[0] + s * d, bm[1] + s * d
            sampled = np.any(np.all((moved_hi >= bs[0]) & (moved_lo <= bs[1]), axis=1))
            if sampled:  # a meeting the samples see is never filtered out
                assert meets[k], (bm, bs, d)


def test_a_cap_over_the_block_locks_it_in():
    """Loose in a half-space on the plate; with a cap over it (resting on the plate), no direction
    is free: it is locked, and only the cap is loose, upwards."""
    plate = box((0.12, 0.08, 0.02), (0, 0, -0.01))
    block = box((0.03, 0.03, 0.02), (0, 0, 0.01))
    cap = trimesh.boolean.difference(
        [box((0.05, 0.05, 0.03), (0, 0, 0.015)), box((0.0302, 0.0302, 0.0201), (0, 0, 0.01))],
        engine="manifold",
    )
    g = blocking_graph(Product(("plate", "block", "cap"), (plate, block, cap), (), "m"), sphere="icosphere1")
    up = g.directions[:, 2]
    assert g.free(1, [0, 1])[up > 0.1].all()
    assert not g.free(1, [0, 1, 2]).any()  # locked
    cap_free = g.free(2, [0, 1, 2])
    assert cap_free[np.argmax(up)] and not cap_free[up < 0.1].any()


def test_free_cones_of_the_blocks_task_and_the_filter_they_make(nextage):
    """`blocks` with cones: each block on the tray is free in the upper half-space (less what the
    next block takes away), so at 70 deg only orientations within 20 deg of level keep them,
    where the one removal direction (+z) keeps orientations within 110 deg."""
    import dataclasses

    from dualasm.precedence import with_free_cones
    from dualasm.space import AssemblySpace
    from dualasm.task import load_task

    task = load_task("blocks")
    task = dataclasses.replace(
        task, steps=tuple(dataclasses.replace(s, threshold_deg=70.0) for s in task.steps)
    )
    cones = with_free_cones(task)
    for k in range(1, len(task.steps) + 1):
        seated = cones.seated(k)
        assert [s.part for s in seated] == [s.part for s in task.steps[:k]]  # nothing locks a block
        for s in seated:
            assert np.all(s.directions[:, 2] > -1e-6) and len(s.directions) > 20  # a cone above the tray
    space = AssemblySpace.for_task(task)
    single, coned = space.for_step(task, 4), space.for_step(cones, 4)
    assert 0 < len(coned) < len(single) and np.all(np.isin(coned, single))
    tilt = lambda poses: np.degrees(np.arccos(space.T_world_asm[poses][:, 2, 2]))  # noqa: E731
    assert tilt(coned).max() < 20.0 and tilt(single).max() > 90.0


def test_the_graph_is_the_same_swept_in_two_processes(product, monkeypatch):
    from dualasm.precedence import _pool

    monkeypatch.setattr(_pool, "LEAST_SWEEPS", 1)  # this small product's sweeps shared too
    one = blocking_graph(product, sphere="icosphere1", use_cache=False, processes=1)
    two = blocking_graph(product, sphere="icosphere1", use_cache=False, processes=2)
    assert np.array_equal(one.travel, two.travel) and np.array_equal(one.blocks, two.blocks)
    assert np.isfinite(one.travel).any() and np.isinf(one.travel).any()


def test_a_worker_rebuilds_the_meshes_and_sweeps_them_alike(product):
    """What a worker process does, here: the meshes rebuilt from their arrays (vertex normals
    given: the inset moves along them) sweep to the same travel."""
    from dualasm.precedence import _pool
    from dualasm.precedence._blocking import _sweep_chunk

    d = candidate_directions(None, "icosphere1")
    sweeps = [(i, j, d[k], 0.1, 2e-4) for i, j in ((1, 0), (2, 0), (0, 2), (1, 2)) for k in range(len(d))]
    arrays = [(m.vertices, m.faces, m.vertex_normals) for m in product.meshes]
    _pool._start(arrays, _Meshes)
    worker = _pool._run_chunk(_sweep_chunk, sweeps)
    here = _sweep_chunk(_Meshes(product.meshes), sweeps)
    assert worker == here and np.isfinite(here).any() and np.isinf(here).any()


def test_a_chunk_whose_worker_died_is_done_here():
    """The sharing loop with a pool whose worker starts, takes two chunks and dies: every chunk
    is done, those two here again, and the workers are sent no more."""
    from concurrent.futures import Future
    from concurrent.futures.process import BrokenProcessPool

    from dualasm.precedence import _pool

    class DyingPool:
        sent = 0

        def submit(self, fn, *args):
            future = Future()
            if fn is _pool._started:
                future.set_result(True)
            else:
                self.sent += 1
                future.set_exception(BrokenProcessPool("a worker died"))
            return future

    pool, chunks = DyingPool(), [[k] for k in range(10)]
    found, elsewhere = _pool._shared(pool, 1, chunks, lambda c: [float(chunks[c][0])], None)  # pyright: ignore[reportArgumentType]
    assert found == [[float(k)] for k in range(10)] and elsewhere == 0
    assert pool.sent == 2  # no chunk sent after the pool broke
