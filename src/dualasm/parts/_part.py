"""``Part``: a rigid part's mesh, convex pieces and mass properties, in its own frame."""

from __future__ import annotations

import logging
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np
import trimesh

from ..errors import DualasmError
from ..geometry import Array
from ._builders import build
from ._mesh import decompose, load_mesh, mend, read_piece_arrays
from ._spheres import cover_with_spheres
from ._stability import RestingFaces, resting_faces

log = logging.getLogger(__name__)

#: Default density [kg/m^3] (a printed plastic part, as in the paper's sets).
DEFAULT_DENSITY = 1200.0


@dataclass(frozen=True, eq=False)
class Part:
    """A rigid part. All geometry is in the part's own frame, in metres."""

    name: str
    mesh: trimesh.Trimesh
    """Watertight surface mesh (part frame) [m]."""
    pieces: tuple[trimesh.Trimesh, ...]
    """Convex pieces whose union is (or tightly covers) the mesh, for collision and physics."""
    mass: float
    """[kg]"""
    com: Array = field(repr=False)
    """Centre of mass ``(3,)`` [m], part frame."""
    inertia: Array = field(repr=False)
    """Inertia tensor about the centre of mass ``(3, 3)`` [kg m^2], part frame axes."""
    source: str = ""
    """Where the geometry came from: a file path or ``builder:NAME``."""

    @classmethod
    def from_trimesh(
        cls,
        name: str,
        mesh: trimesh.Trimesh,
        pieces: list[trimesh.Trimesh] | tuple[trimesh.Trimesh, ...],
        *,
        mass: float | None = None,
        density: float = DEFAULT_DENSITY,
        source: str = "",
    ) -> Part:
        """A part from a watertight mesh and its convex pieces; mass from density unless given."""
        _check_watertight(mesh, source or name)
        if density <= 0 or (mass is not None and mass <= 0):
            raise DualasmError(
                f"{name}: mass {mass} / density {density}: expected positive numbers (kg, kg/m^3)"
            )
        volume = float(mesh.volume)
        mass = float(mass) if mass is not None else density * volume
        inertia = np.asarray(mesh.moment_inertia, dtype=float) * (mass / volume)
        return cls(
            name=name,
            mesh=mesh,
            pieces=tuple(pieces),
            mass=mass,
            com=np.asarray(mesh.center_mass, dtype=float),
            inertia=inertia,
            source=source,
        )

    @classmethod
    def from_mesh(
        cls,
        name: str,
        path: str | Path,
        *,
        scale: float = 1.0,
        mass: float | None = None,
        density: float = DEFAULT_DENSITY,
        decompose_threshold: float = 0.05,
        max_extent: float | None = None,
        pieces: list[trimesh.Trimesh] | None = None,
    ) -> Part:
        """A part from an STL/OBJ/PLY file; ``scale`` converts file units to metres (0.001 for mm).

        Its convex pieces: ``pieces`` when given; a convex mesh is its own single piece;
        otherwise the mesh is decomposed with CoACD (concavity threshold
        ``decompose_threshold``, relative to the part's size). A mesh more than ``max_extent``
        [m] across (when given) is refused before anything else.
        """
        mesh = read_part_mesh(path, scale=scale, max_extent=max_extent)
        if pieces is None:
            pieces = [mesh] if mesh.is_convex else decompose(mesh, decompose_threshold)
        return cls.from_trimesh(name, mesh, pieces, mass=mass, density=density, source=str(path))

    @classmethod
    def from_builder(
        cls,
        name: str,
        builder: str,
        params: Mapping[str, object] | None = None,
        *,
        mass: float | None = None,
        density: float = DEFAULT_DENSITY,
    ) -> Part:
        """A part from a procedural builder (see ``BUILDERS``); it keeps the builder's convex pieces."""
        mesh, pieces = build(builder, params)
        return cls.from_trimesh(name, mesh, pieces, mass=mass, density=density, source=f"builder:{builder}")

    @cached_property
    def resting(self) -> RestingFaces:
        """The faces this part can rest on, on a flat table."""
        return resting_faces(self.mesh, self.com)

    @cached_property
    def spheres(self) -> tuple[Array, Array]:
        """Centres ``(k, 3)`` [m] and radii ``(k,)`` [m] of spheres covering the solid (part frame),
        as the fast collision checker models a carried part; fitted once per part."""
        return cover_with_spheres(self.mesh)

    @property
    def extents(self) -> Array:
        """Axis-aligned size ``(3,)`` [m] in the part frame."""
        return np.asarray(self.mesh.extents, dtype=float)

    @property
    def volume(self) -> float:
        """[m^3]"""
        return float(self.mesh.volume)


def read_part_mesh(
    path: str | Path, *, scale: float = 1.0, max_extent: float | None = None
) -> trimesh.Trimesh:
    """A part's mesh from a file [m], mended where that is safe and refused when it stays open
    or is more than ``max_extent`` [m] across (checked before any slow work)."""
    mesh = load_mesh(path, scale=scale)
    size = float(np.max(mesh.extents))
    if max_extent is not None and size > max_extent:
        hint = " (is the file in millimetres? then mesh_scale = 0.001)" if scale == 1.0 else ""
        raise DualasmError(
            f"{path}: found a part {size:.3g} m across; expected at most {max_extent} m, in metres{hint}"
        )
    mended = mend(mesh)
    if mended.steps:
        log.warning("%s: mended the mesh: %s", path, "; ".join(mended.steps))
    _check_watertight(mended.mesh, str(path))  # before decomposing: CoACD cannot mend an open mesh
    return mended.mesh


def read_pieces(path: str | Path, *, scale: float = 1.0) -> list[trimesh.Trimesh]:
    """Convex pieces from a file: ``.npz`` as dualasm writes them (see :func:`save_pieces`), or a
    mesh file in which each connected body is a piece (taken as its convex hull)."""
    path = Path(path)
    if path.suffix.lower() == ".npz":
        if not path.is_file():
            raise DualasmError(f"{path}: pieces file not found")
        try:
            pieces = read_piece_arrays(path)
        except (OSError, KeyError, ValueError) as exc:
            raise DualasmError(f"{path}: could not read convex pieces ({exc})") from None
        return [trimesh.Trimesh(p.vertices * scale, p.faces, process=False) for p in pieces]
    bodies = load_mesh(path, scale=scale).split(only_watertight=False)
    return [b.convex_hull for b in bodies]


def _check_watertight(mesh: trimesh.Trimesh, where: str) -> None:
    if mesh.is_watertight and mesh.volume > 0:
        return
    if not mesh.is_watertight:
        open_edges = len(trimesh.grouping.group_rows(mesh.edges_sorted, require_count=1))
        raise DualasmError(
            f"{where}: mesh is not watertight ({open_edges} open edges after merging vertices within "
            "1 µm, dropping degenerate faces and uniting closed pieces); expected a closed surface: "
            "close its holes (e.g. MeshLab's 'Close Holes') and export again"
        )
    raise DualasmError(
        f"{where}: mesh encloses volume {mesh.volume:.3g} m^3; expected a positive volume "
        "(are the face normals inverted? trimesh.repair.fix_inversion mends that)"
    )
