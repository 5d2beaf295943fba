"""Pieces that ship with the package: the built-in tasks' meshes are found by their shape, moved
or not, and never decomposed on a first run; the index stays in step with the files."""

import json
from typing import ClassVar

import numpy as np
import pytest
import trimesh

from dualasm.bench._decompose import bench_decompose
from dualasm.cli import main
from dualasm.parts import _mesh, _shipped, decompose_all, read_part_mesh, read_pieces

PLUMBERS = _shipped.BUILTIN / "fabrica-plumbers-block_meshes"


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("DUALASM_CACHE", str(tmp_path / "cache"))
    monkeypatch.setattr(_mesh, "_pieces_memo", {})
    return tmp_path / "cache"


class _Recorded:
    """Stands in for the decomposition's workers: records each batch, gives every mesh a box."""

    calls: ClassVar[list[tuple[int, float]]] = []

    def __init__(self, jobs, threshold, *, in_process):
        self.jobs = jobs
        if jobs:
            self.calls.append((len(jobs), threshold))

    def finish(self, progress):
        return [[trimesh.creation.box((0.01, 0.01, 0.01))]] * len(self.jobs)

    def stop(self):
        pass


def no_decomposing(monkeypatch):
    class Refused(_Recorded):
        def __init__(self, jobs, threshold, *, in_process):
            if jobs:
                pytest.fail(f"decomposed {len(jobs)} meshes although their pieces ship")
            super().__init__(jobs, threshold, in_process=in_process)

    monkeypatch.setattr(_mesh, "_Workers", Refused)


def test_the_index_lists_every_shipped_concave_mesh_under_its_current_key():
    index = json.loads(_shipped.INDEX.read_text(encoding="utf-8"))
    assert index == _shipped.index_entries(_mesh.shipped_key)  # else: python -m dualasm.parts._shipped
    assert len({e["pieces"].split("/")[0] for e in index.values()}) == 4  # the four Fabrica tasks


def test_a_shipped_mesh_moved_elsewhere_gets_its_pieces_without_decomposing(cache, monkeypatch):
    no_decomposing(monkeypatch)
    mesh = read_part_mesh(PLUMBERS / "part2.ply")
    expected = read_pieces(PLUMBERS / "part2_pieces.npz")
    moved = mesh.copy()
    moved.apply_translation([0.3, -0.2, 0.05])
    here, there = decompose_all([mesh, moved])
    assert len(here) == len(there) == len(expected)
    for a, b, e in zip(here, there, expected, strict=True):
        assert np.allclose(a.vertices, e.vertices, atol=1e-12)
        assert np.allclose(b.vertices, e.vertices + np.array([0.3, -0.2, 0.05]), atol=1e-12)
    assert not cache.exists()  # nothing decomposed, nothing written


def test_a_changed_mesh_or_other_settings_are_decomposed(cache, monkeypatch):
    calls = []
    monkeypatch.setattr(_Recorded, "calls", calls)
    monkeypatch.setattr(_mesh, "_Workers", _Recorded)
    mesh = read_part_mesh(PLUMBERS / "part0.ply")
    decompose_all([mesh], 0.05, shipped=False)
    decompose_all([mesh], 0.08)
    bent = mesh.copy()
    bent.vertices[0] += [0.0, 0.0, 2e-4]  # a vertex moved by 0.2 mm: another shape
    decompose_all([bent])
    assert calls == [(1, 0.05), (1, 0.08), (1, 0.05)]


def test_init_on_a_fabrica_folder_decomposes_nothing_on_a_first_run(cache, monkeypatch, tmp_path, capsys):
    no_decomposing(monkeypatch)
    folder = _shipped.BUILTIN.parent.parent / "data" / "fabrica" / "plumbers_block"
    out = tmp_path / "plumbers.toml"
    assert main(["init", str(folder), "--out", str(out)]) == 0
    written = sorted((tmp_path / "plumbers_meshes").glob("*_pieces.npz"))
    assert [p.name for p in written] == [f"part{k}_pieces.npz" for k in range(5)]
    part2 = read_pieces(tmp_path / "plumbers_meshes" / "part2_pieces.npz")
    assert len(part2) == len(read_pieces(PLUMBERS / "part2_pieces.npz")) > 1


def test_bench_decompose_reads_the_shipped_pieces(monkeypatch, capsys):
    no_decomposing(monkeypatch)
    (row,) = bench_decompose(["fabrica-plumbers-block"], unknown=False)
    assert row.meshes == 5 and row.unknown_s is None
    assert row.pieces == sum(len(read_pieces(p)) for p in PLUMBERS.glob("*_pieces.npz"))
    assert main(["bench", "decompose", "--assemblies", "fabrica-plumbers-block", "--known-only"]) == 0
    assert "fabrica-plumbers-block" in " ".join(capsys.readouterr().out.split())
    assert main(["bench", "decompose", "--assemblies", "fabrica-bem"]) == 2
    assert "expected one of fabrica-beam" in capsys.readouterr().err
