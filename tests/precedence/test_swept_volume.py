"""The swept-volume test of a part moving along a line, against coal's collision check at
dense steps, and the travel the blocking graph measures with it: a fin thinner than an advance
still blocks, a shaft sliding in its bore stops at its shoulder."""

import coal  # pyright: ignore[reportMissingImports]  # compiled, found via a .pth
import numpy as np
import pytest
import trimesh

from dualasm.precedence import Product
from dualasm.precedence._blocking import MIN_ADVANCE_M, TRAVEL_EXACT_M, _Meshes, _travel, blocking_graph
from dualasm.precedence._sweep import Swept, bvh, sweep_meets


def box(size, centre) -> trimesh.Trimesh:
    m = trimesh.creation.box(size)
    m.apply_translation(centre)
    return m


def _bvh(mesh):
    return bvh(mesh.vertices, mesh.faces)


def _sampled(moving, still, d, lo, hi, step=2e-5) -> bool:
    """Whether ``moving`` collides with ``still`` at any of dense offsets along ``d`` (coal)."""
    a, b = _bvh(moving), _bvh(still)
    for s in np.arange(lo, hi + step, step):
        T = coal.Transform3s()
        T.setTranslation(s * d)
        if coal.collide(a, T, b, coal.Transform3s(), coal.CollisionRequest(), coal.CollisionResult()):
            return True
    return False


def _turned(mesh, rng):
    out = mesh.copy()
    out.apply_transform(trimesh.transformations.random_rotation_matrix(rng.random(3)))
    return out


@pytest.mark.parametrize("seed", range(6))
def test_the_swept_volume_meets_what_dense_steps_meet(seed):
    rng = np.random.default_rng(seed)
    shapes = [trimesh.creation.box((0.02, 0.01, 0.006)), trimesh.creation.icosphere(1, 0.006)]
    shapes.append(trimesh.creation.cylinder(0.004, 0.02, sections=12))
    moving, still = (_turned(shapes[k], rng) for k in rng.integers(0, 3, 2))
    still.apply_translation(rng.uniform(-0.012, 0.012, 3) + np.array([0.03, 0.0, 0.0]))
    lo, hi = 0.0, 0.06
    for d in trimesh.unitize(np.array([[1.0, 0, 0], *rng.normal(size=(7, 3)) * [1, 0.3, 0.3]])):
        if _sampled(moving, still, d, lo, lo):
            continue  # the test is for a part clear of the other at its start
        found = sweep_meets(Swept(moving.vertices, moving.faces), _bvh(moving),
                            Swept(still.vertices, still.faces), _bvh(still), d, lo, hi)  # fmt: skip
        assert found == _sampled(moving, still, d, lo, hi), (seed, d)


def test_a_part_swept_over_a_small_one_meets_it():
    """The small part lies wholly inside the volume the big one sweeps: no surface crosses the
    silhouette's quads, only the segment test sees it."""
    plate = box((0.05, 0.05, 0.002), (0, 0, 0))
    bead = trimesh.creation.icosphere(1, 0.0005)
    bead.apply_translation([0.04, 0.0, 0.0])
    d = np.array([1.0, 0.0, 0.0])
    args = (Swept(plate.vertices, plate.faces), _bvh(plate), Swept(bead.vertices, bead.faces), _bvh(bead), d)
    assert sweep_meets(*args, 0.0, 0.05, at_end=False)
    assert not sweep_meets(*args, 0.0, 0.005)  # stops short of it


def test_a_fin_thinner_than_an_advance_blocks_a_blade_sliding_along_its_base():
    """Stepping the blade forward by :data:`MIN_ADVANCE_M` while it slides on the base (their
    gap smaller than that) steps over the 0.1 mm fin standing on the base 130 mm ahead; the
    swept volume does not."""
    fin = box((0.0001, 0.04, 0.02), (0.0502, 0, 0.01))
    base = trimesh.boolean.union([box((0.2, 0.04, 0.01), (0, 0, -0.005)), fin], engine="manifold")
    blade = box((0.0005, 0.02, 0.01), (-0.08, 0, 0.005))  # 0.5 mm thick along x, on the base
    product = Product(("base", "blade"), (base, blade), (), "m")
    meshes = _Meshes(product.meshes)
    d = np.array([1.0, 0.0, 0.0])
    travel = _travel(meshes, 1, 0, d, 0.2)
    assert np.isfinite(travel) and travel > TRAVEL_EXACT_M  # it runs into the fin, far on
    stepped, s = float("inf"), 0.0  # what stepping alone finds: nothing (the test's teeth)
    while s <= 0.2:
        if (gap := meshes.distance(1, s * d, 0)) <= 0.0:
            stepped = s
            break
        s += max(gap, MIN_ADVANCE_M)
    assert np.isinf(stepped)
    assert blocking_graph(product, sphere="icosphere1", use_cache=False).blocks[1, 0, 0]


def test_a_shaft_sliding_in_its_bore_stops_at_its_shoulder():
    """Travel within :data:`TRAVEL_EXACT_M` is measured to an advance: the shaft slides 6 mm along
    its bore (0.2 mm clearance) before its collar meets the housing."""
    housing = trimesh.boolean.difference(
        [box((0.04, 0.04, 0.03), (0, 0, 0)), trimesh.creation.cylinder(0.0052, 0.05, sections=32)],
        engine="manifold",
    )
    collar = trimesh.creation.cylinder(0.009, 0.004, sections=32)
    shaft = trimesh.boolean.union(
        [
            trimesh.creation.cylinder(0.005, 0.06, sections=32),
            collar.apply_translation([0, 0, 0.015 + 0.006 + 0.002]),
        ],
        engine="manifold",
    )
    meshes = _Meshes((housing, shaft))
    travel = _travel(meshes, 1, 0, np.array([0.0, 0.0, -1.0]), 0.1)
    assert 0.006 <= travel <= 0.006 + MIN_ADVANCE_M + 2e-4  # the inset lets it go 0.2 mm farther
    assert np.isinf(_travel(meshes, 1, 0, np.array([0.0, 0.0, 1.0]), 0.1))  # out the way it came


def test_the_slack_of_a_seat_is_within_the_travel_measured():
    base, block = box((0.1, 0.1, 0.01), (0, 0, -0.005)), box((0.02,) * 3, (0, 0, 0.01))
    product = Product(("base", "block"), (base, block), (), "m")
    graph = blocking_graph(product, sphere="icosphere1", use_cache=False)
    assert graph.loose(1, [0, 1], 0.003).any()
    with pytest.raises(ValueError, match="travel is measured only within"):
        graph.loose(1, [0, 1], TRAVEL_EXACT_M)
