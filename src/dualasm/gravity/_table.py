"""The table as a support: a part that stands on the table cannot leave its seat downwards."""

from __future__ import annotations

import numpy as np

from ..geometry import Array
from ..geometry.tolerances import TABLE_SUPPORT

#: A free direction points down, into the table, when its z is below minus this.
DOWN_Z = 1e-6


def table_blocks(directions: Array, vertices: Array, T_world_part: Array, table_height: float) -> np.ndarray:
    """``(k,) bool``: which of a part's free ``directions (k, 3)`` (world frame) the table
    blocks, the part's mesh ``vertices (n, 3)`` (its frame) at ``T_world_part``: those that
    point down, when its lowest point is within :data:`TABLE_SUPPORT` of the table top."""
    d = np.asarray(directions, dtype=float).reshape(-1, 3)
    z = np.asarray(vertices, dtype=float) @ T_world_part[2, :3] + T_world_part[2, 3]
    stands = float(z.min()) <= table_height + TABLE_SUPPORT
    return (d[:, 2] < -DOWN_Z) & stands
