"""Geometric validation of a task: settling onto the table, stable start poses, overlaps."""

from __future__ import annotations

import itertools
import logging

import numpy as np
import trimesh

from ..errors import DualasmError
from ..geometry import Array, axis_angle_to_matrix, matrix_to_rpy, tolerances, transform_points
from ..parts import Part
from ._model import Task

log = logging.getLogger(__name__)


def settle(part: Part, T: Array, where: str) -> Array:
    """Move a table-frame pose along z so the part's lowest point touches the table (z = 0)."""
    z_low = float((part.mesh.vertices @ T[:3, :3].T + T[:3, 3])[:, 2].min())
    if abs(z_low) > tolerances.SETTLE_REPORT:
        log.warning("%s: settled onto the table by %.1f mm along z", where, -z_low * 1e3)
    T = T.copy()
    T[2, 3] -= z_low
    return T


def check_stable(part: Part, T: Array, where: str) -> None:
    """A start pose must rest on one of the part's resting faces."""
    down = T[:3, :3].T @ np.array([0.0, 0.0, -1.0])  # world down, in the part frame
    normals = part.resting.normals
    if len(normals) == 0:
        raise DualasmError(f"{where}: part {part.name!r} has no stable resting face on a flat table")
    angles = np.arccos(np.clip(normals @ down, -1.0, 1.0))
    best = int(np.argmin(angles))
    if angles[best] <= tolerances.STABLE_ANGLE:
        return
    # the smallest rotation of the start pose that brings the nearest resting face down
    n_world = T[:3, :3] @ normals[best]
    axis = np.cross(n_world, [0.0, 0.0, -1.0])
    norm = np.linalg.norm(axis)
    axis = axis / norm if norm > 1e-12 else np.array([1.0, 0.0, 0.0])
    R = axis_angle_to_matrix(axis, angles[best]) @ T[:3, :3]
    rpy = (np.round(np.degrees(matrix_to_rpy(R)), 1) + 0.0).tolist()  # + 0.0: no -0.0
    raise DualasmError(
        f"{where}: part {part.name!r} would not rest in this pose (its nearest resting face is "
        f"{np.degrees(angles[best]):.1f} deg away); expected a stable resting pose, "
        f"e.g. the nearest stable placement rpy_deg = {rpy}"
    )


def check_no_overlap(parts: list[Part], poses: list[Array], where: str, what: str) -> None:
    """No two parts at ``poses`` intersect by more than ``tolerances.OVERLAP_VOLUME`` or
    ``tolerances.OVERLAP_FRACTION`` of the smaller one's volume (CAD's tessellated curves
    interfere by that much where the parts only touch)."""
    meshes = [p.mesh.copy().apply_transform(T) for p, T in zip(parts, poses, strict=True)]
    for i, j in itertools.combinations(range(len(parts)), 2):
        lo = np.maximum(meshes[i].bounds[0], meshes[j].bounds[0])
        hi = np.minimum(meshes[i].bounds[1], meshes[j].bounds[1])
        if np.any(hi - lo <= 0):
            continue
        inter = trimesh.boolean.intersection([meshes[i], meshes[j]], engine="manifold")
        with np.errstate(invalid="ignore"):  # touching parts leave a degenerate intersection
            volume = float(inter.volume) if len(inter.faces) else 0.0
        allowed = max(
            tolerances.OVERLAP_VOLUME, tolerances.OVERLAP_FRACTION * min(meshes[i].volume, meshes[j].volume)
        )
        if volume > allowed:
            raise DualasmError(
                f"{where}: parts {parts[i].name!r} and {parts[j].name!r} overlap {what} by "
                f"{volume * 1e9:.1f} mm^3; expected them apart (touching is fine, and an overlap of up to "
                f"{allowed * 1e9:.1f} mm^3)"
            )


def check_on_table(task: Task, center: Array, size: Array, robot_name: str) -> None:
    """Every part's start pose within the table top (``center`` and ``size``, xy [m])."""
    lo, hi = np.asarray(center) - np.asarray(size) / 2, np.asarray(center) + np.asarray(size) / 2
    for i, p in enumerate(task.parts):
        xy = transform_points(p.T_table_start, p.part.mesh.vertices)[:, :2]
        if np.all(xy >= lo) and np.all(xy <= hi):
            continue
        at = np.round(p.T_table_start[:2, 3], 3).tolist()
        raise DualasmError(
            f"{task.source}: parts[{i}].start: {p.name} at xy {at} m reaches off the table; expected it "
            f"within the table of robot {robot_name} (x in [{lo[0]:.2f}, {hi[0]:.2f}], "
            f"y in [{lo[1]:.2f}, {hi[1]:.2f}] m)"
        )
