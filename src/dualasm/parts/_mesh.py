"""Meshes as they come from CAD: read (STL/OBJ/PLY, in metres), mended where a seam is open,
and split into convex pieces once per distinct mesh (cached by content and settings)."""

from __future__ import annotations

import logging
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path

import numpy as np
import trimesh

from ..cache import cache_dir, content_key, save_arrays
from ..errors import DualasmError
from ..geometry import Array
from ._copies import same_shape

log = logging.getLogger(__name__)

MESH_SUFFIXES = (".stl", ".obj", ".ply")
#: Vertices closer than this are one vertex when a mesh is mended [m].
MERGE_M = 1e-6
#: Bumped when the decomposition's settings or its post-processing change.
DECOMPOSE_VERSION = 2
#: CoACD's tree search, smaller than its defaults (depth 3, 150 iterations, 20 nodes, 2000
#: samples): 2-5x faster on the Fabrica parts, as many pieces, the same fit.
COACD_SEARCH: dict[str, int] = {
    "mcts_max_depth": 2,
    "mcts_iterations": 40,
    "mcts_nodes": 10,
    "resolution": 1000,
}
#: Meshes with more faces are simplified (quadric decimation) to this many before decomposing,
#: when the result stays closed and within :data:`SIMPLIFY_VOLUME` of the volume.
SIMPLIFY_FACES = 10_000
SIMPLIFY_VOLUME = 0.005

_pieces_memo: dict[str, list[trimesh.Trimesh]] = {}


def forget_pieces() -> None:
    """Forget the convex pieces read or made in this process (the disk cache stays)."""
    _pieces_memo.clear()


def load_mesh(path: str | Path, *, scale: float = 1.0) -> trimesh.Trimesh:
    """Read a mesh file as one ``Trimesh`` in metres."""
    path = Path(path)
    if path.suffix.lower() not in MESH_SUFFIXES:
        raise DualasmError(
            f"{path}: mesh format {path.suffix!r} is not supported; expected one of "
            f"{', '.join(MESH_SUFFIXES)}"
        )
    if path.is_dir():
        raise DualasmError(f"{path}: is a folder; expected a mesh file")
    if not path.is_file():
        raise DualasmError(f"{path}: mesh file not found")
    if not scale > 0:
        raise DualasmError(f"{path}: mesh scale {scale}: expected a positive factor to metres")
    mesh = _read(path, process=True)
    if not mesh.is_watertight:  # merging coincident vertices can pinch a closed surface where
        raw = _read(path, process=False)  # two sheets of it meet: the file's own vertices kept
        if raw.is_watertight and raw.volume > 0:
            mesh = unpinched(raw)
    if len(mesh.faces) == 0:
        raise DualasmError(f"{path}: mesh has no faces")
    mesh.apply_scale(scale)
    return mesh


#: How far [m] :func:`unpinched` moves a vertex the file has twice at one place.
UNPINCH_M = 2e-6


def unpinched(mesh: trimesh.Trimesh) -> trimesh.Trimesh:
    """``mesh`` (closed with its own vertices) with each vertex that has a twin at the same place
    moved :data:`UNPINCH_M` inwards along its own normal: the two sheets that meet there stay
    apart through any later merge of coincident vertices (an STL file keeps no vertex indices)."""
    v = np.asarray(mesh.vertices)
    _, inverse, counts = np.unique(np.round(v, 9), axis=0, return_inverse=True, return_counts=True)
    twins = counts[inverse.ravel()] > 1
    if not twins.any():
        return mesh
    moved = v.copy()
    moved[twins] -= UNPINCH_M * np.asarray(mesh.vertex_normals)[twins]
    log.info("%d vertices the file has twice moved %g um inwards apart", int(twins.sum()), UNPINCH_M * 1e6)
    return trimesh.Trimesh(moved, mesh.faces, process=False)


def _read(path: Path, *, process: bool) -> trimesh.Trimesh:
    try:
        mesh = trimesh.load_mesh(path, process=process)
    except Exception as exc:  # trimesh raises many types for unreadable files
        raise DualasmError(f"{path}: could not read mesh ({exc})") from exc
    return mesh.to_mesh() if isinstance(mesh, trimesh.Scene) else mesh


@dataclass(frozen=True)
class Mended:
    """A mesh after :func:`mend`, and what was done to it."""

    mesh: trimesh.Trimesh
    steps: tuple[str, ...]
    """What changed, in words (empty: nothing needed mending)."""


def mend(mesh: trimesh.Trimesh) -> Mended:
    """A closed version of ``mesh`` where that takes only what CAD exports usually need: vertices
    within :data:`MERGE_M` merged, degenerate and duplicate faces dropped, normals made
    consistent, and closed pieces that overlap united (manifold3d). A mesh that is still open
    comes back as it is (the caller says so)."""
    if mesh.is_watertight and mesh.volume > 0:
        return Mended(mesh, ())
    steps = []
    m = mesh.copy()
    n_vertices, n_faces = len(m.vertices), len(m.faces)
    m.merge_vertices(digits_vertex=max(int(-np.log10(MERGE_M)), 0))
    m.update_faces(m.nondegenerate_faces(height=MERGE_M / 10))
    m.update_faces(m.unique_faces())
    m.remove_unreferenced_vertices()
    if (len(m.vertices), len(m.faces)) != (n_vertices, n_faces):
        steps.append(
            f"merged vertices within {MERGE_M * 1e6:g} µm and dropped degenerate or duplicate faces "
            f"({n_vertices} -> {len(m.vertices)} vertices, {n_faces} -> {len(m.faces)} faces)"
        )
    trimesh.repair.fix_normals(m)
    if not m.is_watertight:
        components = m.split(only_watertight=False, repair=False)  # no hole filling behind our back
        closed = [c for c in components if c.is_watertight]
        if closed and len(closed) < len(components):
            steps.append(f"dropped {len(components) - len(closed)} open pieces")
        if len(closed) > 1:
            m = trimesh.boolean.union(closed, engine="manifold")
            steps.append(f"united {len(closed)} closed pieces")
        elif closed:
            m = closed[0]
    if not m.is_watertight:
        filled, note = fill_holes(m)
        with np.errstate(invalid="ignore", divide="ignore"):  # a filled sheet encloses nothing
            closed = filled.is_watertight and abs(filled.volume) > 0
        if closed:
            m = filled
            steps.append(note)
    if m.is_watertight and m.volume < 0:
        m.invert()
        steps.append("turned its faces outwards")
    return Mended(m, tuple(steps))


def fill_holes(mesh: trimesh.Trimesh) -> tuple[trimesh.Trimesh, str]:
    """``mesh`` with each hole in its surface (a loop of edges that only one face uses) closed by
    a fan of triangles from the loop's centroid, oriented as the faces around it; and what was
    added (holes, their largest loop, the area against the surface's)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    directed = mesh.edges  # (3f, 2), each face's edges in its winding
    key = np.sort(directed, axis=1)
    _, inverse, counts = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    boundary = directed[counts[inverse.ravel()] == 1]
    if not len(boundary):
        return mesh, "no holes"
    n = len(mesh.vertices)
    graph = coo_matrix((np.ones(len(boundary)), (boundary[:, 0], boundary[:, 1])), shape=(n, n))
    _, label = connected_components(graph, directed=False)
    loops, edge_loop = np.unique(label[boundary[:, 0]], return_inverse=True)
    rims = [mesh.vertices[np.unique(boundary[edge_loop == k])] for k in range(len(loops))]
    centroids = np.array([r.mean(axis=0) for r in rims])
    flat = max(_off_plane(r) for r in rims)
    # each new face runs against its neighbour's winding along the rim
    faces = np.column_stack([boundary[:, 1], boundary[:, 0], n + edge_loop.ravel()])
    out = trimesh.Trimesh(
        np.vstack([mesh.vertices, centroids]), np.vstack([mesh.faces, faces]), process=False
    )
    added = float(out.area - mesh.area)
    note = (
        f"filled {len(loops)} hole{'s' * (len(loops) > 1)} (the largest a loop of "
        f"{int(np.bincount(edge_loop.ravel()).max())} edges, within {flat * 1e3:.2f} mm of a plane), "
        f"adding {added * 1e6:.1f} mm^2 ({added / max(mesh.area, 1e-18):.1%} of its surface)"
    )
    return out, note


def _off_plane(points: Array) -> float:
    """How far [m] the farthest of ``points`` lies from their best-fit plane."""
    centred = points - points.mean(axis=0)
    normal = np.linalg.svd(centred, full_matrices=False)[2][-1]
    return float(np.abs(centred @ normal).max())


def decompose(
    mesh: trimesh.Trimesh, threshold: float = 0.05, *, use_cache: bool = True
) -> list[trimesh.Trimesh]:
    """Approximate convex decomposition with CoACD (seeded, so repeatable), done once per distinct
    shape and ``threshold`` (copies moved elsewhere share it): kept in this process and in the
    cache folder."""
    return decompose_all([mesh], threshold, use_cache=use_cache)[0]


def decompose_all(
    meshes: list[trimesh.Trimesh],
    threshold: float = 0.05,
    *,
    use_cache: bool = True,
    shipped: bool = True,
    progress: Callable[[int, int], None] | None = None,
) -> list[list[trimesh.Trimesh]]:
    """:func:`decompose` for several meshes, the distinct uncached ones at once, one process
    per core. A shape whose pieces ship with the package (a built-in task's mesh) is read
    unless ``shipped`` is false. ``progress(done, total)`` hears of each uncached shape
    decomposed (before the first too)."""
    with Decomposition(meshes, threshold, use_cache=use_cache, shipped=shipped) as pending:
        return pending.wait(progress)


class Decomposition:
    """The pieces of ``meshes`` (:func:`decompose_all`), their uncached shapes decomposed in
    worker processes that start at once when ``early`` (one per core; the others as those end),
    so that other work goes on meanwhile; :meth:`wait` for them. Leaving the ``with`` block stops
    every worker still running (after an error or Ctrl-C: none is left behind)."""

    def __init__(
        self,
        meshes: list[trimesh.Trimesh],
        threshold: float = 0.05,
        *,
        use_cache: bool = True,
        shipped: bool = True,
        early: bool = False,
    ) -> None:
        from ._shipped import shipped_pieces  # here: `python -m dualasm.parts._shipped` runs it

        self.threshold, self.use_cache = threshold, use_cache
        self.centres = [np.asarray(m.vertices, dtype=np.float64).mean(axis=0) for m in meshes]
        self.keys = [_piece_key(m, c, threshold) for m, c in zip(meshes, self.centres, strict=True)]
        todo: dict[str, tuple[trimesh.Trimesh, Array]] = {}
        self.copies: dict[str, tuple[str, Array]] = {}  # key -> (the key of the shape it copies, R)
        for mesh, centre, key in zip(meshes, self.centres, self.keys, strict=True):
            path = cache_dir() / f"pieces-{key}.npz"
            if key in _pieces_memo or key in todo or key in self.copies:
                continue
            if use_cache and path.is_file():
                _pieces_memo[key] = read_piece_arrays(path)
                continue
            ready = shipped_pieces(shipped_key(mesh, centre, threshold)) if use_cache and shipped else None
            if ready is not None:  # a built-in task's mesh: its pieces ship with the package
                _pieces_memo[key] = ready
                continue
            original = _copy_of(mesh, centre, todo)
            if original is not None:
                self.copies[key] = original
            else:
                todo[key] = (mesh, centre)
        self.todo = list(todo)
        jobs = [(np.asarray(m.vertices) - c, np.asarray(m.faces)) for m, c in todo.values()]
        self.workers = _Workers(jobs, threshold, in_process=not early)

    def __enter__(self) -> Decomposition:
        return self

    def __exit__(self, *_exc) -> None:
        self.workers.stop()

    def wait(self, progress: Callable[[int, int], None] | None = None) -> list[list[trimesh.Trimesh]]:
        """Each mesh's pieces, once every worker has ended (``progress`` as :func:`decompose_all`'s);
        again, at once."""
        found = self.workers.finish(progress or (lambda _done, _total: None)) if self.todo else []
        for key, pieces in zip(self.todo, found, strict=True):
            _pieces_memo[key] = pieces
        for key, (original, R) in self.copies.items():  # turned (or mirrored) copies: pieces turned too
            _pieces_memo[key] = [
                trimesh.Trimesh(p.vertices @ R.T, p.faces).convex_hull for p in _pieces_memo[original]
            ]
        if self.copies:
            log.info("%d meshes are turned copies of others: decomposed once", len(self.copies))
        for key in [*self.todo, *self.copies]:
            if self.use_cache:
                save_pieces(cache_dir() / f"pieces-{key}.npz", _pieces_memo[key])
        self.todo, self.copies = [], {}
        return [
            [trimesh.Trimesh(p.vertices + c, p.faces, process=False) for p in _pieces_memo[key]]
            for key, c in zip(self.keys, self.centres, strict=True)
        ]


def _copy_of(mesh: trimesh.Trimesh, centre: Array, todo: dict) -> tuple[str, Array] | None:
    """The key of a mesh in ``todo`` that ``mesh`` is a turned or mirrored copy of, and the
    rotation ``R`` taking that one's centred vertices onto this one's; ``None`` when none is."""
    v = np.asarray(mesh.vertices, dtype=np.float64) - centre
    for key, (other, c) in todo.items():
        if len(other.vertices) != len(v) or len(other.faces) != len(mesh.faces):
            continue
        R = same_shape(np.asarray(other.vertices, dtype=np.float64) - c, v)
        if R is not None:
            return key, R
    return None


def _piece_key(mesh: trimesh.Trimesh, centre: Array, threshold: float, *, coacd: str | None = None) -> str:
    """The shape's key, blind to where it is: vertices about their mean, to the nanometre, with
    the decomposition's settings and the version of CoACD (``coacd``, default: the one installed)."""
    version = _coacd_version() if coacd is None else coacd
    return content_key(
        np.round(np.asarray(mesh.vertices, dtype=np.float64) - centre, 9) + 0.0,
        np.asarray(mesh.faces, dtype=np.int64),
        f"{threshold!r} coacd {version} {sorted(COACD_SEARCH.items())} v{DECOMPOSE_VERSION}",
    )


def shipped_key(mesh: trimesh.Trimesh, centre: Array, threshold: float = 0.05) -> str:
    """The key under which a shape's shipped pieces are found: :func:`_piece_key` for any version
    of CoACD (the pieces stay valid when CoACD is upgraded)."""
    return _piece_key(mesh, centre, threshold, coacd="any")


def simplified(mesh: trimesh.Trimesh) -> trimesh.Trimesh:
    """``mesh`` with at most :data:`SIMPLIFY_FACES` faces when decimation keeps it closed and its
    volume within :data:`SIMPLIFY_VOLUME`; else ``mesh`` itself."""
    if len(mesh.faces) <= SIMPLIFY_FACES:
        return mesh
    try:
        small = mesh.simplify_quadric_decimation(face_count=SIMPLIFY_FACES)
    except (ImportError, ValueError) as exc:  # fast-simplification missing or refusing the mesh
        log.info("kept %d faces for the decomposition (%s)", len(mesh.faces), exc)
        return mesh
    if small.is_watertight and abs(small.volume / mesh.volume - 1.0) <= SIMPLIFY_VOLUME:
        return small
    return mesh


class _Workers:
    """CoACD on each ``(vertices, faces)`` job: in worker processes, one per core at a time (CoACD
    aborts when two threads run it), the first started at once; or, ``in_process``, in this
    process when there is one job or one core."""

    def __init__(self, jobs: list[tuple[Array, np.ndarray]], threshold: float, *, in_process: bool) -> None:
        self.jobs, self.threshold = jobs, threshold
        cores = os.cpu_count() or 1
        self.in_process = in_process and (len(jobs) <= 1 or cores == 1)
        self.slots = max(1, min(len(jobs), cores))
        self.running: list[tuple[int, subprocess.Popen]] = []
        self.next, self.done = 0, 0
        self.tmp: tempfile.TemporaryDirectory | None = None
        if jobs and not self.in_process:
            self.tmp = tempfile.TemporaryDirectory(prefix="dualasm-pieces-")
            self.folder = Path(self.tmp.name)
            for k, (v, f) in enumerate(jobs):
                np.savez(self.folder / f"in{k}.npz", vertices=v, faces=f)
            self._launch()

    def _launch(self) -> None:
        while self.next < len(self.jobs) and len(self.running) < self.slots:
            k, folder = self.next, self.folder
            command = [sys.executable, "-m", "dualasm.parts._coacd_worker"]
            command += [str(folder / f"in{k}.npz"), str(folder / f"out{k}.npz"), repr(self.threshold)]
            with open(folder / f"err{k}.txt", "w", encoding="utf-8") as err:  # a file: never a full pipe
                self.running.append((k, subprocess.Popen(command, stderr=err)))
            self.next += 1

    def finish(self, progress: Callable[[int, int], None]) -> list[list[trimesh.Trimesh]]:
        """The pieces of every job, in order, once all have ended."""
        total = len(self.jobs)
        if total:
            progress(0, total)
        if self.in_process:
            found = []
            for v, f in self.jobs:
                found.append(_coacd(trimesh.Trimesh(v, f, process=False), self.threshold))
                progress(len(found), total)
            return found
        try:
            while self.running:
                ended = [job for job in self.running if job[1].poll() is not None]
                for job in ended:  # a core frees when any worker ends
                    self.running.remove(job)
                    _finish(job, self.folder)
                    self.done += 1
                    progress(self.done, total)
                self._launch()
                if not ended:
                    time.sleep(0.02)
            return [read_piece_arrays(self.folder / f"out{k}.npz") for k in range(total)]
        finally:
            self.stop()

    def stop(self) -> None:
        """No worker left running; the jobs' folder removed."""
        for _, process in self.running:
            process.kill()
            process.wait()
        self.running = []
        if self.tmp is not None:
            self.tmp.cleanup()
            self.tmp = None


def _finish(job: tuple[int, subprocess.Popen], folder: Path) -> None:
    k, process = job
    process.wait()
    if process.returncode != 0:
        err = (folder / f"err{k}.txt").read_text(encoding="utf-8", errors="replace").strip()
        raise DualasmError(
            f"convex decomposition of mesh {k + 1} failed (exit {process.returncode}): {err[-500:]}"
        )


def _coacd(mesh: trimesh.Trimesh, threshold: float) -> list[trimesh.Trimesh]:
    import coacd

    coacd.set_log_level("error")
    source = simplified(mesh)
    search = COACD_SEARCH
    hulls = coacd.run_coacd(
        coacd.Mesh(source.vertices, source.faces),
        threshold=threshold,
        seed=0,
        mcts_max_depth=search["mcts_max_depth"],
        mcts_iterations=search["mcts_iterations"],
        mcts_nodes=search["mcts_nodes"],
        resolution=search["resolution"],
    )
    log.info("decomposed %d faces into %d convex pieces", len(source.faces), len(hulls))
    return [trimesh.Trimesh(v, f).convex_hull for v, f in hulls]


def _coacd_version() -> str:
    try:
        return metadata.version("coacd")
    except metadata.PackageNotFoundError:
        return "unknown"


def save_pieces(path: Path, pieces: list[trimesh.Trimesh]) -> None:
    """Convex pieces to one ``.npz`` file (what :func:`read_piece_arrays` reads)."""
    save_arrays(path, _piece_arrays(pieces))


def _piece_arrays(pieces: list[trimesh.Trimesh]) -> dict[str, np.ndarray]:
    return {
        "vertices": np.concatenate([p.vertices for p in pieces]),
        "faces": np.concatenate([p.faces for p in pieces]).astype(np.int64),
        "n_vertices": np.array([len(p.vertices) for p in pieces]),
        "n_faces": np.array([len(p.faces) for p in pieces]),
    }


def read_piece_arrays(path: Path) -> list[trimesh.Trimesh]:
    with np.load(path, allow_pickle=False) as data:
        v_end, f_end = np.cumsum(data["n_vertices"]), np.cumsum(data["n_faces"])
        vertices, faces = data["vertices"], data["faces"]
    v_start, f_start = v_end - np.diff(v_end, prepend=0), f_end - np.diff(f_end, prepend=0)
    return [
        trimesh.Trimesh(vertices[v0:v1], faces[f0:f1], process=False)
        for v0, v1, f0, f1 in zip(v_start, v_end, f_start, f_end, strict=True)
    ]
