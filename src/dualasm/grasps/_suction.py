"""Suction grasps: a cup pressed on a facet point, its whole disc inside the facet."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..geometry import frames_along, make_pose
from ..parts import Part
from ._facets import Facets, sample_facets
from ._synthesis import GraspSet


@dataclass(frozen=True)
class SuctionConfig:
    cup_radius: float = 0.01
    """Radius of the cup's disc [m]; the disc must lie inside the facet."""
    spacing: float = 0.005
    """Distance between cup centres sampled on a facet [m]."""
    max_per_facet: int = 30
    spins: int = 4
    """Turns of the tool about the approach axis per point."""
    max_com_distance: float = 0.06
    """Cup centre at most this far from the centre of mass [m]."""
    seed: int = 0


def suction_grasps(part: Part, config: SuctionConfig = SuctionConfig()) -> GraspSet:
    """Suction grasps of ``part``: TCP at the cup centre on the facet, x (approach) into the
    facet, width 0, both contacts the cup centre."""
    facets = Facets.of(part.mesh)
    rng = np.random.default_rng(config.seed)
    p, f = sample_facets(
        facets,
        config.spacing,
        config.cup_radius,
        config.max_per_facet,
        rng,
        part.com,
        config.max_com_distance,
    )
    n = facets.normal[f]
    base = frames_along(-n)  # z along the approach
    theta = 2 * np.pi * np.arange(config.spins) / config.spins
    u, v = base[:, :, 0], base[:, :, 1]
    y = np.cos(theta)[None, :, None] * u[:, None] + np.sin(theta)[None, :, None] * v[:, None]
    x = np.broadcast_to(-n[:, None], y.shape)
    R = np.stack([x, y, np.cross(x, y)], axis=-1).reshape(-1, 3, 3)
    k = config.spins
    contacts = np.repeat(np.stack([p, p], axis=1), k, axis=0)
    return GraspSet(
        part.name,
        make_pose(R, np.repeat(p, k, axis=0)),
        np.zeros(len(R)),
        contacts,
        np.repeat(np.stack([f, f], axis=1), k, axis=0),
    )
