"""Convex pieces fitted to their mates at the assembled pose, for a physics model that judges a
seat where the meshes touch: a piece that spans a concave part's hole fills what its mate
occupies (the simulator then pushes the mate out of a seat the CAD gives it), and two pieces
that over-fill the same gap between touching parts grip each other by the overlap.

Each part's pieces are split along the mates' surfaces, then every two parts' pieces that still
come near each other are cut apart; every piece stays convex and keeps a clearance from its
mates (a tight fit becomes a slip fit, which holds less, never more)."""

from __future__ import annotations

import itertools
import zipfile

import coal  # pyright: ignore[reportMissingImports]  # compiled, found via a .pth
import numpy as np
import trimesh

from ..cache import cache_dir, content_key, save_arrays
from ..geometry import Array
from ..task import Task
from ._fit import depth_inside, surfaces

#: How many times a piece may be split in two (so at most 2**this pieces come of one), and cut
#: after that (the mate's side dropped).
MAX_SPLITS, MAX_CUTS = 6, 12
#: How far [m] fitted pieces stay from every mate's surface (and from each other's pieces).
CLEARANCE_M = 5e-5
#: Rounds of cutting two parts' pieces apart, at most.
APART_ROUNDS = 3

Pieces = dict[str, list[trimesh.Trimesh]]


def fitted_pieces(task: Task, clearance: float = CLEARANCE_M, *, use_cache: bool = True) -> Pieces:
    """Each part's convex pieces (its own frame) fitted to its mates at the assembled pose:
    split where they come nearer than ``clearance`` [m] to another part or reach into it, along
    the plane tangent to the mate's surface at the deepest point, moved ``clearance`` off it (a
    half whose middle lies inside another part is dropped; at most :data:`MAX_SPLITS` deep, then
    cut, the mate's side dropped); then every two parts' pieces that still come that near are
    cut apart across their penetration normal. Kept in the cache by what they depend on (the
    parts' meshes, pieces and assembled poses): 2-9 s on the Fabrica assemblies, every verify."""
    if not use_cache:
        return _fitted(task, clearance)
    path = cache_dir() / f"fitted-{_fit_key(task, clearance)}.npz"
    if path.is_file():
        try:
            return _read(path, task)
        except (OSError, ValueError, KeyError, zipfile.BadZipFile):
            pass  # a file from elsewhere: fitted again, and written over
    out = _fitted(task, clearance)
    save_arrays(path, _arrays(out))
    return out


#: The fitting's version, in its cache key: raise it when the fitting changes.
FIT_VERSION = 1


def _fit_key(task: Task, clearance: float) -> str:
    parts = []
    for p in sorted(task.parts, key=lambda q: q.name):
        mesh = p.part.mesh
        parts += [p.name, np.asarray(mesh.vertices, float), np.asarray(mesh.faces, np.int64)]
        parts += [np.asarray(task.T_asm_part(p.name), float)]
        parts += [np.asarray(piece.vertices, float) for piece in p.part.pieces]
    return content_key(f"{FIT_VERSION} {MAX_SPLITS} {MAX_CUTS} {APART_ROUNDS} {clearance!r}", *parts)


def _arrays(pieces: Pieces) -> dict[str, np.ndarray]:
    """The pieces as arrays: ``names`` (the parts in order), per part ``i`` and piece ``k`` its
    vertices ``v{i}_{k}`` and faces ``f{i}_{k}``, and the pieces per part ``count``."""
    names = list(pieces)
    out = {"names": np.array(names, dtype=str), "count": np.array([len(pieces[n]) for n in names])}
    for i, name in enumerate(names):
        for k, m in enumerate(pieces[name]):
            out[f"v{i}_{k}"] = np.asarray(m.vertices, float)
            out[f"f{i}_{k}"] = np.asarray(m.faces, np.int64)
    return out


def _read(path, task: Task) -> Pieces:
    """The pieces :func:`_arrays` wrote (``KeyError`` when they are not every part's)."""
    with np.load(path, allow_pickle=False) as data:
        names, count = data["names"].tolist(), data["count"].tolist()
        if sorted(names) != sorted(p.name for p in task.parts):
            raise KeyError(path)
        return {
            name: [trimesh.Trimesh(data[f"v{i}_{k}"], data[f"f{i}_{k}"], process=False) for k in range(n)]
            for i, (name, n) in enumerate(zip(names, count, strict=True))
        }


def _fitted(task: Task, clearance: float) -> Pieces:
    around = surfaces(task, corners=True)
    out: Pieces = {}
    for p in task.parts:
        others = [q.name for q in task.parts if q.name != p.name]
        if not others:
            out[p.name] = list(p.part.pieces)
            continue
        to_own = np.linalg.inv(task.T_asm_part(p.name))
        points = np.vstack([around[n][0] for n in others]) @ to_own[:3, :3].T + to_own[:3, 3]
        normals = np.vstack([around[n][1] for n in others]) @ to_own[:3, :3].T
        mates = [_moved(task.part(n).part.mesh, to_own @ task.T_asm_part(n)) for n in others]
        fit = _Fit(points, normals, mates, clearance)
        out[p.name] = [q for piece in p.part.pieces for q in fit.split(piece, MAX_SPLITS)]
    return _apart(task, out, clearance)


class _Fit:
    """The mates' surface (points, outward normals) and solids, in one part's frame."""

    def __init__(self, points: Array, normals: Array, mates: list[trimesh.Trimesh], clearance: float):
        self.points, self.normals, self.mates, self.clearance = points, normals, mates, clearance

    def split(
        self, piece: trimesh.Trimesh, splits_left: int, near: Array | None = None
    ) -> list[trimesh.Trimesh]:
        """``piece`` in pieces at least the clearance from every mate (``near``: the indices of
        the mates' points that may lie that near it)."""
        found = self._deepest(piece, np.arange(len(self.points)) if near is None else near)
        if found is None or splits_left <= -MAX_CUTS:
            return [] if self._inside_a_mate(piece) else [piece]
        at, n, near = found
        sides = (n, -n) if splits_left > 0 else (n,)  # out of splits: cut the mate's side off
        out = []
        for side in sides:
            half = _keep(piece, side, at)
            if half is not None:
                out += self.split(half, splits_left - 1, near)
        return out

    def _deepest(self, piece: trimesh.Trimesh, near: np.ndarray) -> tuple[Array, Array, np.ndarray] | None:
        """Where to split ``piece``: a point of the plane and its normal (away from the mate),
        and the mates' points that may lie near it; ``None`` when it keeps the clearance. (A
        corner poking through a mate's face between the surface's samples is left to
        :func:`_apart`, against the mate's pieces.)"""
        c = self.clearance
        lo, hi = piece.bounds
        near = near[np.all((self.points[near] >= lo - c) & (self.points[near] <= hi + c), axis=1)]
        depth = depth_inside(piece, self.points[near], grow=c)
        if depth.max(initial=0.0) <= 1e-7:
            return None
        i = near[int(np.argmax(depth))]
        n = self.normals[i] / max(float(np.linalg.norm(self.normals[i])), 1e-12)
        return self.points[i] + c * n, n, near

    def _inside_a_mate(self, piece: trimesh.Trimesh) -> bool:
        middle = np.asarray(piece.center_mass if piece.is_volume else piece.centroid)[None]
        return any(bool(m.contains(middle)[0]) for m in self.mates)


def _apart(task: Task, pieces: Pieces, clearance: float) -> Pieces:
    """``pieces`` with every two parts' pieces that come nearer than ``clearance`` at the
    assembled pose (both over-filling the same gap between the meshes) cut apart."""
    names = [p.name for p in task.parts]
    placed: dict[str, list[trimesh.Trimesh | None]] = {
        n: [_moved(q, task.T_asm_part(n)) for q in pieces[n]] for n in names
    }
    convex = _Convexes()
    for _ in range(APART_ROUNDS):
        cuts = 0
        for a, b in itertools.combinations(names, 2):
            for i, j in _near_pairs(placed[a], placed[b], clearance):
                apart = _cut_apart(placed[a][i], placed[b][j], clearance, convex)
                if apart is not None:
                    placed[a][i], placed[b][j] = apart
                    cuts += 1
        if not cuts:
            break
    back = {n: np.linalg.inv(task.T_asm_part(n)) for n in names}
    return {n: [_moved(q, back[n]) for q in placed[n] if q is not None] for n in names}


def _cut_apart(P: trimesh.Trimesh | None, Q: trimesh.Trimesh | None, clearance: float, convex: _Convexes):
    """The convex pieces ``P`` and ``Q`` cut apart along the plane across their penetration (or
    nearest approach) normal, ``clearance`` between them; ``None`` when they are that far apart
    already (or either is gone)."""
    if P is None or Q is None:
        return None
    res, identity = coal.DistanceResult(), coal.Transform3s()
    if coal.distance(convex(P), identity, convex(Q), identity, coal.DistanceRequest(), res) >= clearance:
        return None
    n = np.asarray(res.normal, dtype=float)
    middle = (np.asarray(res.getNearestPoint1()) + np.asarray(res.getNearestPoint2())) / 2
    return _keep(P, -n, middle - n * clearance / 2), _keep(Q, n, middle + n * clearance / 2)


def _keep(piece: trimesh.Trimesh, normal: Array, at: Array) -> trimesh.Trimesh | None:
    """The side of the convex ``piece`` where ``normal . (x - at) >= 0`` (``None``: nothing)."""
    half = trimesh.intersections.slice_mesh_plane(piece, normal, at, cap=True)
    if half is None or len(half.faces) < 4 or half.volume <= 1e-12:
        return None
    return half.convex_hull


def _moved(mesh: trimesh.Trimesh, T: np.ndarray) -> trimesh.Trimesh:
    out = mesh.copy()
    out.apply_transform(T)
    return out


def _near_pairs(A: list[trimesh.Trimesh | None], B: list[trimesh.Trimesh | None], gap: float) -> np.ndarray:
    """``(k, 2)`` indices of the pieces of ``A`` and ``B`` whose boxes come within ``gap``."""

    def boxes(pieces):
        out = np.full((len(pieces), 2, 3), np.nan)  # a piece gone: no box, near nothing
        for k, q in enumerate(pieces):
            if q is not None:
                out[k] = q.bounds
        return out

    a, b = boxes(A), boxes(B)
    near = np.all(a[:, None, 0] <= b[None, :, 1] + gap, axis=2) & np.all(
        b[None, :, 0] <= a[:, None, 1] + gap, axis=2
    )
    return np.argwhere(near)


class _Convexes:
    """coal's convex shape of each piece, made once (a piece is cut into new ones, never changed)."""

    def __init__(self) -> None:
        self.made: dict[int, tuple[trimesh.Trimesh, object]] = {}

    def __call__(self, mesh: trimesh.Trimesh):
        if id(mesh) not in self.made:
            points = coal.StdVec_Vec3s()
            points.extend(list(np.asarray(mesh.vertices, dtype=float)))
            self.made[id(mesh)] = (
                mesh,
                coal.Convex.convexHull(points, False, None),
            )  # the mesh kept: ids stay unique
        return self.made[id(mesh)][1]
