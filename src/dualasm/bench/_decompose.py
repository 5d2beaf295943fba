"""``dualasm bench decompose``: the time a first and a later run spend decomposing the Fabrica
assemblies' meshes into convex pieces.

The meshes are those of the built-in ``fabrica-*`` tasks (what ``dualasm init`` writes from the
Fabrica folders and decomposes). Each setting starts from an empty process memory: a first run
with an empty cache folder, where shapes whose pieces ship with the package are read; the same
without the shipped pieces, as for meshes the package does not know (CoACD, one process per
core); a later run, reading the cache folder the run before filled."""

from __future__ import annotations

import os
import tempfile
import time
from collections.abc import Callable
from typing import NamedTuple

from ..errors import DualasmError
from ..files import BUILTIN_TASKS
from ..parts import decompose_all, forget_pieces, read_part_mesh

DECOMPOSE_ASSEMBLIES = ("fabrica-beam", "fabrica-car", "fabrica-gamepad", "fabrica-plumbers-block")


def check_decompose_names(names: list[str]) -> None:
    for name in names:
        if name not in DECOMPOSE_ASSEMBLIES:
            raise DualasmError(
                f"bench decompose: unknown assembly {name!r}; expected one of "
                f"{', '.join(DECOMPOSE_ASSEMBLIES)}"
            )


class DecomposeRow(NamedTuple):
    assembly: str
    meshes: int
    """Its concave meshes."""
    pieces: int
    first_s: float
    """[s] with an empty cache folder (the shipped pieces read) ..."""
    unknown_s: float | None
    """... the same without the shipped pieces (``None``: not run) ..."""
    later_s: float
    """... and again, reading the cache folder."""


def bench_decompose(
    names: list[str], *, unknown: bool = True, progress: Callable[[str], None] = lambda _: None
) -> list[DecomposeRow]:
    """Per assembly: how many concave meshes, their pieces, and the seconds of each run."""
    check_decompose_names(names)
    rows = []
    for name in names:
        meshes = [read_part_mesh(p) for p in sorted((BUILTIN_TASKS / f"{name}_meshes").glob("*.ply"))]
        meshes = [m for m in meshes if not m.is_convex]
        seconds, pieces = _runs(meshes, name, unknown, progress)
        rows.append(
            DecomposeRow(
                name, len(meshes), pieces, seconds["first"], seconds.get("unknown"), seconds["later"]
            )
        )
    return rows


def _runs(meshes, name: str, unknown: bool, progress) -> tuple[dict[str, float], int]:
    """The seconds of each run, each from an empty process memory and a new cache folder; the pieces."""
    seconds: dict[str, float] = {}
    pieces: list = []
    saved = os.environ.get("DUALASM_CACHE")
    with tempfile.TemporaryDirectory(prefix="dualasm-bench-") as tmp:
        os.environ["DUALASM_CACHE"] = tmp
        try:
            for label, shipped in (("first", True), ("unknown", False), ("later", True)):
                if label == "unknown" and not unknown:
                    continue
                progress(f"{name}: {label} run")
                forget_pieces()
                start = time.perf_counter()
                pieces = decompose_all(meshes, shipped=shipped)
                seconds[label] = time.perf_counter() - start
        finally:
            forget_pieces()
            if saved is None:
                os.environ.pop("DUALASM_CACHE", None)
            else:
                os.environ["DUALASM_CACHE"] = saved
    return seconds, sum(len(p) for p in pieces)
