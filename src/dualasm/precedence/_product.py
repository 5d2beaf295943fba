"""A product as CAD gives it: one mesh per part in its assembled pose, in one frame, in some
unit; read into metres (the unit given, or guessed from the product's size), each mesh mended."""

from __future__ import annotations

import logging
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

from ..errors import DualasmError
from ..geometry import Array
from ..parts import MESH_SUFFIXES, check_fit, load_mesh, mend

log = logging.getLogger(__name__)

#: File units and their factor to metres.
UNITS = {"mm": 1e-3, "cm": 1e-2, "m": 1.0}
#: A product a dual-arm robot assembles on a table measures this much across [m]; a unit that
#: puts the product's size in this range is a candidate when none is given.
PRODUCT_SIZE = (0.02, 0.8)


@dataclass(frozen=True, eq=False)
class Product:
    """Parts in their assembled pose, in the product's frame, in metres."""

    names: tuple[str, ...]
    meshes: tuple[trimesh.Trimesh, ...]
    files: tuple[Path, ...]
    units: str
    """The files' unit (``mm``, ``cm`` or ``m``)."""
    notes: tuple[str, ...] = ()
    """What was inferred or mended, one line each."""

    def __len__(self) -> int:
        return len(self.names)

    def index(self, name: str) -> int:
        return self.names.index(name)

    @property
    def extents(self) -> Array:
        """Size of the assembled product along the frame's axes ``(3,)`` [m]."""
        v = np.vstack([m.vertices for m in self.meshes])
        return np.ptp(v, axis=0)


def mesh_files(sources: Sequence[str | Path]) -> list[Path]:
    """The mesh files named, or found (sorted) in the folders named."""
    files: list[Path] = []
    for s in sources:
        p = Path(s)
        if p.is_dir():
            found = sorted(f for f in p.iterdir() if f.suffix.lower() in MESH_SUFFIXES)
            if not found:
                raise DualasmError(f"{p}: no mesh files here (expected {', '.join(MESH_SUFFIXES)})")
            files.extend(found)
        elif p.is_file():
            files.append(p)
        else:
            raise DualasmError(f"{p}: no such file or folder")
    names = [f.stem for f in files]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise DualasmError(f"two meshes would be the same part: {', '.join(twice)} (rename one)")
    if len(files) < 2:
        raise DualasmError(f"{len(files)} mesh found; a product has at least two parts")
    return files


def guess_units(size: float) -> list[str]:
    """The units that make a product ``size`` (file units) across a plausible size (see
    :data:`PRODUCT_SIZE`)."""
    lo, hi = PRODUCT_SIZE
    return [u for u, f in UNITS.items() if lo <= size * f <= hi]


def read_product(sources: Sequence[str | Path], units: str | None = None) -> Product:
    """Read the meshes of ``sources`` (files, or folders of them) as one product."""
    files = mesh_files(sources)
    if units is not None and units not in UNITS:
        raise DualasmError(f"--units {units!r}: expected one of {', '.join(UNITS)}")
    raw = [load_mesh(f) for f in files]
    notes = []
    if units is None:
        size = float(np.ptp(np.vstack([m.vertices for m in raw]), axis=0).max())
        fits = guess_units(size)
        if len(fits) != 1:
            options = " or ".join(f"{size * UNITS[u]:.3g} m in {u}" for u in fits) or "no unit fits"
            raise DualasmError(
                f"the product is {size:.4g} units across: {options}; say which with --units {'|'.join(UNITS)}"
            )
        units = fits[0]
        notes.append(f"units: {units} (guessed: the product is {size * UNITS[units]:.3g} m across)")
    meshes = []
    for f, m in zip(files, raw, strict=True):
        m.apply_scale(UNITS[units])
        mended = mend(m)
        if mended.steps:
            notes.append(f"{f.name}: mended: {'; '.join(mended.steps)}")
        if not mended.mesh.is_watertight:
            raise DualasmError(
                f"{f}: mesh is not watertight and could not be mended; close it and export again"
            )
        meshes.append(mended.mesh)
    names = tuple(f.stem for f in files)
    for (i, j), found in check_fit(names, meshes, "the product, as assembled").items():  # in seconds
        notes.append(
            f"interference: {names[i]} and {names[j]} reach {found.depth * 1e3:.2f} mm into each other "
            f"({found.volume * 1e9:.1f} mm^3; a press fit or tessellation): taken as contact"
        )
    return Product(names, tuple(meshes), tuple(files), units, tuple(notes))
