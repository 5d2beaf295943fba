"""Collision geometry of a URDF's links as trimesh meshes in each link's frame."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

from ..errors import DualasmError
from ..robot import RobotConfig, mount_key, resolve_mesh, robot_urdf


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


def link_shapes(config: RobotConfig, *, visual: bool = False) -> list[LinkShape]:
    """Every ``<collision>`` element of a robot config's URDF (or every ``<visual>`` one), mounted
    grippers included (read once per file version and mount: the planner asks on every plan)."""
    urdf = config.urdf
    key = (str(urdf), urdf.stat().st_mtime_ns if urdf.is_file() else 0, mount_key(config), visual)
    if key not in _SHAPES:
        shapes = []
        for link in robot_urdf(config).robot.links:
            for col in link.visuals if visual else link.collisions:
                T = np.eye(4) if col.origin is None else np.asarray(col.origin, dtype=float)
                shapes.append(_shape(link.name, col.geometry, T, urdf))
        _SHAPES[key] = tuple(shapes)
    return list(_SHAPES[key])


_SHAPES: dict[tuple, tuple[LinkShape, ...]] = {}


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
    raise DualasmError(f"{urdf_path}: link {link!r} has a collision or visual element without geometry")
