"""Collision geometry of a URDF's links as trimesh meshes in each link's frame."""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

from ..errors import DualasmError


@dataclass(frozen=True, eq=False)
class LinkShape:
    """One collision element: a primitive (``box``/``cylinder``/``sphere``) or a mesh."""

    link: str
    kind: str
    T_link_shape: np.ndarray
    size: tuple[float, ...]
    """box (x, y, z); cylinder (radius, length); sphere (radius,); mesh: scale (3,)."""
    mesh: trimesh.Trimesh
    """The shape as a mesh in its own frame (for meshes: as loaded, scaled)."""


def link_shapes(urdf_path: str | Path) -> list[LinkShape]:
    """Every ``<collision>`` element of a URDF (read once per file and version of it: the
    planner asks for them on every plan)."""
    path = Path(urdf_path)
    if not path.is_file():
        return _read_link_shapes(path)  # its own error
    stat = path.stat()
    return list(_cached_link_shapes(str(path.resolve()), stat.st_mtime_ns, stat.st_size))


@functools.lru_cache(maxsize=8)
def _cached_link_shapes(path: str, _mtime_ns: int, _size: int) -> tuple[LinkShape, ...]:
    return tuple(_read_link_shapes(Path(path)))


def _read_link_shapes(urdf_path: Path) -> list[LinkShape]:
    import yourdfpy

    urdf = yourdfpy.URDF.load(str(urdf_path), build_scene_graph=False, load_meshes=False)
    shapes = []
    for link in urdf.robot.links:
        for col in link.collisions:
            T = np.eye(4) if col.origin is None else np.asarray(col.origin, dtype=float)
            shapes.append(_shape(link.name, col.geometry, T, urdf_path))
    return shapes


def _shape(link: str, g, T: np.ndarray, urdf_path: Path) -> LinkShape:
    if g.box is not None:
        size = tuple(float(v) for v in g.box.size)
        return LinkShape(link, "box", T, size, trimesh.creation.box(size))
    if g.cylinder is not None:
        r, h = float(g.cylinder.radius), float(g.cylinder.length)
        # the 32-gon around the circle: a mesh that contains the true cylinder
        mesh = trimesh.creation.cylinder(r / np.cos(np.pi / 32), h, sections=32)
        return LinkShape(link, "cylinder", T, (r, h), mesh)
    if g.sphere is not None:
        r = float(g.sphere.radius)
        return LinkShape(link, "sphere", T, (r,), trimesh.creation.icosphere(3, r))
    if g.mesh is not None:
        scale = np.ones(3) if g.mesh.scale is None else np.broadcast_to(np.asarray(g.mesh.scale, float), 3)
        path = resolve_mesh(g.mesh.filename, urdf_path)
        try:
            mesh = trimesh.load_mesh(path, force="mesh")
        except Exception as exc:
            raise DualasmError(
                f"{urdf_path}: link {link!r}: could not load collision mesh {path} ({exc})"
            ) from exc
        mesh.apply_scale(scale)
        return LinkShape(link, "mesh", T, tuple(scale), mesh)
    raise DualasmError(f"{urdf_path}: link {link!r} has a collision element without geometry")


def resolve_mesh(filename: str, urdf_path: Path) -> Path:
    """A mesh path from a URDF: ``package://pkg/rest`` is searched for upwards from the URDF."""
    if filename.startswith("file://"):
        return Path(filename[7:])
    if filename.startswith("package://"):
        package, _, rest = filename[10:].partition("/")
        for folder in urdf_path.resolve().parents:
            for candidate in (folder / package / rest, folder / rest):
                if candidate.is_file():
                    return candidate
        raise DualasmError(f"{urdf_path}: mesh {filename} not found above the URDF")
    path = Path(filename)
    return path if path.is_absolute() else urdf_path.parent / path
