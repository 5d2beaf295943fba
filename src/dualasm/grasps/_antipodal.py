"""Antipodal grasps on curved surfaces (as WRS and ASAP sample them): contact points sampled on
the faces no planar facet grasp covers, each paired with the last surface crossing straight
through the part, kept when the line between them lies inside both contacts' friction cones
and each finger pad meets the part first at its contact (not on a bump beside it)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import trimesh

from ..geometry import Array, frames_along
from ..geometry.tolerances import OPEN_MARGIN
from ..parts import Part
from ..robot import GripperConfig
from ._facets import Facets, sample_facets

if TYPE_CHECKING:
    from ._synthesis import GraspConfig

#: How far [m] outside the surface the pad's rays start, and how much closer than its contact
#: [m] the pad may meet the part elsewhere.
PAD_OFFSET, PAD_TOLERANCE = 0.005, 0.0005
#: Rays around each contact, on a circle of the pad's half width.
PAD_RAYS = 8


def curved_faces(part: Part, spacing: float, edge_margin: float) -> np.ndarray:
    """``(f,) bool``: the faces of ``part``'s mesh on no planar facet that holds a facet grasp's
    contact (``spacing`` apart, ``edge_margin`` inside it): where facet grasps cannot go, such as
    the narrow strips a tessellated cylinder is made of."""
    facets = Facets.of(part.mesh)
    _, sampled = sample_facets(facets, spacing, edge_margin, 1, np.random.default_rng(0))
    flat = np.zeros(len(facets), dtype=bool)
    flat[np.unique(sampled)] = True
    return ~flat[facets.face_facet]


def last_crossings(mesh: trimesh.Trimesh, origins: Array, directions: Array) -> tuple[Array, Array]:
    """For each ray, its farthest hit on ``mesh`` ``(n, 3)`` and that face (-1: no hit)."""
    loc, ray, tri = mesh.ray.intersects_location(origins, directions, multiple_hits=True)
    hit = np.zeros_like(origins)
    face = np.full(len(origins), -1)
    if len(ray):
        dist = np.einsum("ij,ij->i", loc - origins[ray], directions[ray])
        order = np.lexsort((dist, ray))
        last = order[np.r_[ray[order][1:] != ray[order][:-1], True]]  # the farthest of each ray
        hit[ray[last]], face[ray[last]] = loc[last], tri[last]
    return hit, face


def first_distances(mesh: trimesh.Trimesh, origins: Array, directions: Array) -> Array:
    """``(n,)`` distance along each ray to its first hit (infinity: none)."""
    loc, ray, _ = mesh.ray.intersects_location(origins, directions, multiple_hits=True)
    out = np.full(len(origins), np.inf)
    if len(ray):
        np.minimum.at(out, ray, np.einsum("ij,ij->i", loc - origins[ray], directions[ray]))
    return out


def pads_meet_contacts(mesh: trimesh.Trimesh, contacts: Array, push: Array, radius: float) -> np.ndarray:
    """``(n,) bool``: a flat pad of ``radius`` [m] moved along ``push`` ``(n, 3)`` (unit) onto the
    part meets it first at ``contacts`` ``(n, 3)``, within :data:`PAD_TOLERANCE`."""
    n = len(contacts)
    F = frames_along(push)  # columns: two axes across each push, and the push
    e1, e2 = F[:, :, 1], -F[:, :, 0]
    theta = 2 * np.pi * np.arange(PAD_RAYS) / PAD_RAYS
    ring = radius * (np.cos(theta)[None, :, None] * e1[:, None] + np.sin(theta)[None, :, None] * e2[:, None])
    start = contacts - push * PAD_OFFSET
    origins = (start[:, None] + ring).reshape(-1, 3)
    d = first_distances(mesh, origins, np.repeat(push, PAD_RAYS, axis=0)).reshape(n, PAD_RAYS)
    return d.min(axis=1) >= PAD_OFFSET - PAD_TOLERANCE


def antipodal_contacts(part: Part, gripper: GripperConfig, config: GraspConfig) -> tuple[Array, Array]:
    """Contact pairs ``(k, 2, 3)`` on the part's curved faces and their closing axes ``(k, 3)``
    (unit, from the first contact to the second): ``points`` samples, each pushed straight
    through the part to its last surface crossing; kept when that crossing's normal lies within
    ``cone_deg`` of the axis, the width fits the jaws, the grasp centre is near the centre of
    mass and both pads meet the part at their contacts."""
    mesh = part.mesh
    curved = curved_faces(part, config.spacing, config.edge_margin)
    area = mesh.area_faces * curved
    if area.sum() <= 0:
        return np.zeros((0, 2, 3)), np.zeros((0, 3))
    p, face = trimesh.sample.sample_surface(
        mesh, config.antipodal_points, face_weight=area, seed=config.seed
    )[:2]
    n = mesh.face_normals[face]
    q, fq = last_crossings(mesh, p + n * 1e-4, -n)
    ok = fq >= 0
    axis = np.zeros_like(p)
    axis[ok] = (q[ok] - p[ok]) / np.maximum(np.linalg.norm(q[ok] - p[ok], axis=1, keepdims=True), 1e-12)
    cos_cone = np.cos(np.radians(config.cone_deg))
    ok &= np.einsum("ij,ij->i", axis, mesh.face_normals[np.maximum(fq, 0)]) >= cos_cone
    width = np.linalg.norm(q - p, axis=1)
    centre = (p + q) / 2
    ok &= (width >= config.min_width) & (width <= gripper.stroke - 2 * OPEN_MARGIN)
    ok &= np.linalg.norm(centre - part.com, axis=1) <= config.max_com_distance
    p, q, axis = p[ok], q[ok], axis[ok]
    radius = min(float(gripper.finger_size[2]) / 2, float(gripper.finger_tip))
    pads = pads_meet_contacts(mesh, p, axis, radius) & pads_meet_contacts(mesh, q, -axis, radius)
    return np.stack([p, q], axis=1)[pads], axis[pads]
