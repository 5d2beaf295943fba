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


def bench_decompose(
    names: list[str], *, unknown: bool = True, progress: Callable[[str], None] = lambda _: None
) -> list[dict]:
    """Per assembly: how many concave meshes, their pieces, and the seconds of each run (``None``
    for the run without shipped pieces when ``unknown`` is false)."""
    check_decompose_names(names)
    rows = []
    for name in names:
        meshes = [read_part_mesh(p) for p in sorted((BUILTIN_TASKS / f"{name}_meshes").glob("*.ply"))]
        meshes = [m for m in meshes if not m.is_convex]
        row: dict = {"assembly": name, "meshes": len(meshes)}
        saved = os.environ.get("DUALASM_CACHE")
        with tempfile.TemporaryDirectory(prefix="dualasm-bench-") as tmp:
            os.environ["DUALASM_CACHE"] = tmp
            try:
                for label, shipped in (("first_s", True), ("unknown_s", False), ("later_s", True)):
                    if label == "unknown_s" and not unknown:
                        row[label] = None
                        continue
                    progress(f"{name}: {label.removesuffix('_s')} run")
                    forget_pieces()
                    start = time.perf_counter()
                    pieces = decompose_all(meshes, shipped=shipped)
                    row[label] = time.perf_counter() - start
                row["pieces"] = sum(len(p) for p in pieces)
            finally:
                forget_pieces()
                if saved is None:
                    os.environ.pop("DUALASM_CACHE", None)
                else:
                    os.environ["DUALASM_CACHE"] = saved
        rows.append(row)
    return rows
