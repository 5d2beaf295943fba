"""What the robot can hit besides itself: the table, parts standing in the workspace, and the
parts a hand carries."""

from __future__ import annotations

import weakref
from dataclasses import dataclass, field

import numpy as np
import trimesh

from ..geometry import Array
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
        """The table top as a box (made once per table: every scene has it)."""
        key = (*table.center, *table.size, table.height, table.thickness)
        if key not in _TABLES:
            cx, cy = table.center
            sx, sy = table.size
            box = trimesh.creation.box(
                (sx, sy, table.thickness),
                trimesh.transformations.translation_matrix((cx, cy, table.height - table.thickness / 2)),
            )
            _TABLES[key] = cls("table", (box,))
        return _TABLES[key]

    @classmethod
    def part(cls, part: Part, T_world_part: Array, name: str | None = None) -> Obstacle:
        """``part`` at ``T_world_part``; the planner asks for the same part at the same pose
        many times, so the last few hundred are kept."""
        T = np.asarray(T_world_part, dtype=float)
        key = (id(part), T.tobytes(), name)
        hit = _RECENT.get(key)
        if hit is not None and hit[0]() is part:
            return hit[1]
        mesh = trimesh.Trimesh(part.mesh.vertices @ T[:3, :3].T + T[:3, 3], part.mesh.faces, process=False)
        out = cls(name or part.name, tuple(moved(p, T) for p in part.pieces), mesh)
        if len(_RECENT) >= 512:
            _RECENT.pop(next(iter(_RECENT)))
        _RECENT[key] = (weakref.ref(part), out)
        return out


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


#: Recently made part obstacles: (id of the part, pose, name) -> (weak reference to the part, obstacle).
_RECENT: dict = {}
#: Table obstacles by their numbers (they hold nothing else).
_TABLES: dict[tuple, Obstacle] = {}

#: The attribute under which a convex piece keeps its planes (pieces are not changed in place).
_PLANES = "_dualasm_planes"


def halfspaces(piece: trimesh.Trimesh) -> Array:
    """Planes ``(h, 4)`` (unit normal, offset) of a convex piece: inside where n·x <= d."""
    known = getattr(piece, _PLANES, None)  # found once per piece (and given to moved copies)
    if known is not None:
        return known
    normals = np.asarray(piece.face_normals)
    offsets = np.einsum("ij,ij->i", normals, piece.triangles[:, 0])
    planes = np.unique(np.round(np.column_stack([normals, offsets]), 12), axis=0)
    setattr(piece, _PLANES, planes)
    return planes


_UNIT_BOX = trimesh.creation.box((2.0, 2.0, 2.0))  # corners at ±1


def box_piece(half: Array, T: Array) -> trimesh.Trimesh:
    """A box of half-extents ``half (3,)`` [m] posed by the rigid transform ``T``, as a convex
    piece (the same mesh as ``trimesh.creation.box``, without its processing: many are made)."""
    T, half = np.asarray(T, dtype=float), np.asarray(half, dtype=float)
    out = trimesh.Trimesh(
        (_UNIT_BOX.vertices * half) @ T[:3, :3].T + T[:3, 3], _UNIT_BOX.faces, process=False
    )
    normals = np.vstack([np.eye(3), -np.eye(3)]) @ T[:3, :3].T
    offsets = np.concatenate([half, half]) + normals @ T[:3, 3]
    setattr(out, _PLANES, np.column_stack([normals, offsets]))
    return out


def moved(piece: trimesh.Trimesh, T: Array) -> trimesh.Trimesh:
    """``piece`` moved by the rigid transform ``T``: a new mesh (the original is untouched) whose
    planes come from the original's, not from its faces again."""
    T = np.asarray(T, dtype=float)
    out = trimesh.Trimesh(piece.vertices @ T[:3, :3].T + T[:3, 3], piece.faces, process=False)
    planes = halfspaces(piece)
    normals = planes[:, :3] @ T[:3, :3].T
    setattr(out, _PLANES, np.column_stack([normals, planes[:, 3] + normals @ T[:3, 3]]))
    return out
