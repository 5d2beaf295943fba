"""What the robot can hit besides itself: the table, parts standing in the workspace, and the
parts a hand carries."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import trimesh

from ..geometry._se3 import Array
from ..parts import Part
from ..robot import TableConfig


@dataclass(frozen=True, eq=False)
class Obstacle:
    """A fixed obstacle as convex pieces in the world frame."""

    name: str
    pieces: tuple[trimesh.Trimesh, ...] = field(repr=False)
    mesh: trimesh.Trimesh | None = field(default=None, repr=False)
    """The part's own surface in the world frame, where the obstacle is a part."""

    @classmethod
    def table(cls, table: TableConfig) -> Obstacle:
        cx, cy = table.center
        sx, sy = table.size
        box = trimesh.creation.box(
            (sx, sy, table.thickness),
            trimesh.transformations.translation_matrix((cx, cy, table.height - table.thickness / 2)),
        )
        return cls("table", (box,))

    @classmethod
    def part(cls, part: Part, T_world_part: Array, name: str | None = None) -> Obstacle:
        return cls(
            name or part.name,
            tuple(p.copy().apply_transform(T_world_part) for p in part.pieces),
            part.mesh.copy().apply_transform(T_world_part),
        )


@dataclass(frozen=True, eq=False)
class Attachment:
    """A part carried by one hand: it moves with that hand's TCP."""

    side: str
    part: Part
    T_tcp_part: Array = field(repr=False)
    name: str | None = None
    """Defaults to the part's name."""

    @property
    def label(self) -> str:
        return self.name or self.part.name


def halfspaces(piece: trimesh.Trimesh) -> Array:
    """Planes ``(h, 4)`` (unit normal, offset) of a convex piece: inside where n·x <= d."""
    normals = np.asarray(piece.face_normals)
    offsets = np.einsum("ij,ij->i", normals, piece.triangles[:, 0])
    planes = np.unique(np.round(np.column_stack([normals, offsets]), 12), axis=0)
    return planes
