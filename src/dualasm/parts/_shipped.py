"""Convex pieces that ship with the package: those of the built-in tasks' meshes, found by the
shape's key, so that the same mesh given again (the Fabrica folders through ``dualasm init``)
is not decomposed on a first run either.

The index, ``task/builtin/pieces-index.json``, maps a key to a pieces file beside the built-in
tasks and to the centre of the mesh it was made from. ``python -m dualasm.parts._shipped``
writes it again after the built-in tasks change; a test fails while it is stale."""

from __future__ import annotations

import functools
import json
import sys
from collections.abc import Callable

import numpy as np
import trimesh

from ..files import BUILTIN_TASKS as BUILTIN

INDEX = BUILTIN / "pieces-index.json"


def shipped_pieces(key: str) -> list[trimesh.Trimesh] | None:
    """The shipped pieces of the shape with ``key``, about its centre (vertices minus their mean);
    ``None`` when none ship."""
    entry = _index().get(key)
    if entry is None:
        return None
    from ._mesh import read_piece_arrays

    centre = np.asarray(entry["centre"], dtype=np.float64)
    pieces = read_piece_arrays(BUILTIN / entry["pieces"])
    return [trimesh.Trimesh(p.vertices - centre, p.faces, process=False) for p in pieces]


@functools.cache
def _index() -> dict[str, dict]:
    if not INDEX.is_file():
        return {}
    return json.loads(INDEX.read_text(encoding="utf-8"))


def index_entries(key_of: Callable[[trimesh.Trimesh, np.ndarray], str]) -> dict[str, dict]:
    """The index of the built-in pieces files: each ``<folder>/<name>_pieces.npz`` whose
    ``<name>.ply`` is not convex, keyed by ``key_of(mesh, centre)``."""
    from ._part import read_part_mesh

    entries: dict[str, dict] = {}
    for pieces in sorted(BUILTIN.glob("*_meshes/*_pieces.npz")):
        mesh = read_part_mesh(pieces.with_name(pieces.name.removesuffix("_pieces.npz") + ".ply"))
        if mesh.is_convex:
            continue
        centre = np.asarray(mesh.vertices, dtype=np.float64).mean(axis=0)
        entries.setdefault(
            key_of(mesh, centre),
            {"pieces": pieces.relative_to(BUILTIN).as_posix(), "centre": centre.tolist()},
        )
    return entries


def main() -> int:
    from ._mesh import shipped_key

    INDEX.write_text(
        json.dumps(index_entries(shipped_key), indent=1, sort_keys=True) + "\n", encoding="utf-8"
    )
    sys.stdout.write(f"wrote {INDEX}\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
