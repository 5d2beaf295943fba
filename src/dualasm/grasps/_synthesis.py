"""Grasp synthesis on planar facets (the paper's method): contact points sampled on each facet,
each paired with the anti-parallel facet across the part, several approach directions about
the closing axis; grasps whose hand would cut into the part itself are dropped."""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np

from ..collision import ConvexSet, hands_free
from ..config import check_fields, config_error
from ..geometry import Array, frames_along, make_pose
from ..geometry.tolerances import OPEN_MARGIN
from ..parts import Part
from ..robot import GripperConfig
from ._facets import Facets, sample_facets

log = logging.getLogger(__name__)

#: Shallow antipodal grasps: how far [m] the fingertips reach past the contacts.
TIP_CLEARANCE = 0.002


@dataclass(frozen=True)
class GraspConfig:
    """The density knobs and filters of grasp synthesis."""

    spacing: float = 0.005
    """Distance between contact points sampled on a facet [m]."""
    max_per_facet: int = 30
    """At most this many contact points per facet."""
    edge_margin: float = 0.0015
    """Contacts stay this far inside their facets [m]."""
    approaches: int = 8
    """Approach directions about each closing axis."""
    normal_tol_deg: float = 10.0
    """Contact normals anti-parallel within this [deg]."""
    max_com_distance: float = 0.16
    """Grasp centre at most this far from the centre of mass [m] (torque)."""
    min_width: float = 0.002
    """Narrowest jaw opening [m]."""
    antipodal_below: int = 64
    """A part with fewer facet grasps than this also gets antipodal grasps on its curved faces
    (0: never)."""
    antipodal_points: int = 800
    """Contact points sampled on a part's curved faces for antipodal grasps."""
    cone_deg: float = 15.0
    """Antipodal grasps: the line between the contacts within this of both surface normals [deg]
    (inside the friction cone, tan 15 deg = 0.27 against a friction of 0.5)."""
    max_grasps: int = 800
    """At most this many grasps per part, spread over its surface and approach directions
    (farthest-point sampling): a curved mesh's many small facets give thousands, and the pairs
    of two parts' grasps are what the planner checks (0: no limit)."""
    seed: int = field(default=0, metadata={"flag": "grasp-seed"})
    """Seeds the choice among contact points when a facet has more than ``max_per_facet``."""

    def __post_init__(self) -> None:
        check_fields(
            self,
            positive=(
                "spacing",
                "max_per_facet",
                "approaches",
                "normal_tol_deg",
                "max_com_distance",
                "antipodal_points",
                "cone_deg",
            ),
            non_negative=("edge_margin", "min_width", "antipodal_below", "max_grasps"),
        )
        if self.cone_deg >= 90.0:
            raise config_error("cone_deg", self.cone_deg, "degrees in (0, 90)")
        if self.normal_tol_deg > 90.0:
            raise config_error("normal_tol_deg", self.normal_tol_deg, "degrees in (0, 90]")


@dataclass(frozen=True, eq=False)
class GraspSet:
    """Parallel-jaw grasps of one part, in the part frame."""

    part: str
    T_part_tcp: Array = field(repr=False)
    """``(g, 4, 4)``: TCP x = approach, y = closing axis, origin at the middle of the contacts (a
    shallow antipodal grasp's back along the approach, its fingertips just past the contacts)."""
    width: Array = field(repr=False)
    """``(g,)`` jaw width at contact [m]."""
    contacts: Array = field(repr=False)
    """``(g, 2, 3)`` contact points [m], part frame."""
    facets: np.ndarray = field(repr=False)
    """``(g, 2)`` facet index of each contact (-1: an antipodal contact on a curved face)."""

    def __len__(self) -> int:
        return len(self.width)

    def subset(self, mask: np.ndarray) -> GraspSet:
        return GraspSet(
            self.part, self.T_part_tcp[mask], self.width[mask], self.contacts[mask], self.facets[mask]
        )

    def with_flips(self) -> GraspSet:
        """These grasps followed by the same grasps turned half a turn about the approach axis
        (the jaws swapped): the same hold for a symmetric gripper, a different wrist roll for the arm."""
        flip = np.diag([1.0, -1.0, -1.0, 1.0])
        return GraspSet(
            self.part,
            np.concatenate([self.T_part_tcp, self.T_part_tcp @ flip]),
            np.tile(self.width, 2),
            np.concatenate([self.contacts, self.contacts[:, ::-1]]),
            np.concatenate([self.facets, self.facets[:, ::-1]]),
        )

    @classmethod
    def joined(cls, a: GraspSet, b: GraspSet) -> GraspSet:
        """The grasps of ``a`` followed by those of ``b`` (the same part)."""
        return cls(
            a.part,
            np.concatenate([a.T_part_tcp, b.T_part_tcp]),
            np.concatenate([a.width, b.width]),
            np.concatenate([a.contacts, b.contacts]),
            np.concatenate([a.facets, b.facets]),
        )

    @property
    def facet_pairs(self) -> int:
        """Pairs of planar facets grasped (antipodal grasps not counted)."""
        return len({tuple(p) for p in self.facets.tolist() if p[0] >= 0})

    @property
    def antipodal(self) -> int:
        """How many of the grasps are antipodal ones on curved faces."""
        return int((self.facets[:, 0] < 0).sum()) if len(self) else 0


def part_grasps(part: Part, gripper: GripperConfig, config: GraspConfig = GraspConfig()) -> GraspSet:
    """The grasps of ``part``: on its planar facets, and antipodal ones on its curved faces when
    the facets give fewer than ``config.antipodal_below``."""
    facet = parallel_grasps(part, gripper, config)
    if len(facet) < config.antipodal_below:
        facet = GraspSet.joined(facet, antipodal_grasps(part, gripper, config))
    if config.max_grasps and len(facet) > config.max_grasps:
        picked = spread(facet.T_part_tcp, config.max_grasps, part.com)
        log.info("%s: %d grasps, %d kept spread over the part", part.name, len(facet), len(picked))
        facet = facet.subset(picked)
    return facet


#: How far [m] a radian of approach direction counts against a metre of position in :func:`spread`.
TURN_M = 0.01


def spread(T_part_tcp: Array, k: int, com: Array) -> np.ndarray:
    """Indices (sorted) of ``k`` of the grasps ``T_part_tcp`` ``(g, 4, 4)`` spread as far apart
    as they go: farthest-point sampling on the tool-centre point and the approach and closing
    axes (a radian counting :data:`TURN_M`), from the grasp nearest the centre of mass. The same
    grasps give the same choice."""
    x = np.concatenate(
        [T_part_tcp[:, :3, 3], TURN_M * T_part_tcp[:, :3, 0], TURN_M * T_part_tcp[:, :3, 1]], axis=1
    )
    picked = np.empty(min(k, len(x)), dtype=np.int64)
    picked[0] = int(np.argmin(np.linalg.norm(T_part_tcp[:, :3, 3] - com, axis=1)))
    nearest = np.linalg.norm(x - x[picked[0]], axis=1)
    for i in range(1, len(picked)):
        picked[i] = int(np.argmax(nearest))
        nearest = np.minimum(nearest, np.linalg.norm(x - x[picked[i]], axis=1))
    return np.sort(picked)


def antipodal_grasps(part: Part, gripper: GripperConfig, config: GraspConfig = GraspConfig()) -> GraspSet:
    """Antipodal grasps of ``part`` on its curved faces (see :mod:`dualasm.grasps._antipodal`),
    ``config.approaches`` about each closing axis, clear of the part itself."""
    from ._antipodal import antipodal_contacts

    contacts, axis = antipodal_contacts(part, gripper, config)
    k = config.approaches
    width = np.linalg.norm(contacts[:, 1] - contacts[:, 0], axis=1)
    deep = _frames(axis, contacts.mean(axis=1), k)
    shallow = deep.copy()  # a thin part on the table: the fingertips must not reach below it
    shallow[:, :3, 3] -= deep[:, :3, 0] * max(gripper.finger_tip - TIP_CLEARANCE, 0.0)
    grasps = GraspSet(
        part.name,
        np.concatenate([deep, shallow]),
        np.tile(np.repeat(width, k), 2),
        np.tile(np.repeat(contacts, k, axis=0), (2, 1, 1)),
        np.full((2 * len(width) * k, 2), -1),
    )
    if not len(grasps):
        return grasps
    free = hands_free(gripper, grasps.T_part_tcp, grasps.width, ConvexSet(part.pieces))[0]
    log.info("%s: %d antipodal contact pairs, %d grasps clear of the part", part.name, len(width), free.sum())
    return grasps.subset(free)


def parallel_grasps(part: Part, gripper: GripperConfig, config: GraspConfig = GraspConfig()) -> GraspSet:
    """All parallel-jaw grasps of ``part`` for ``gripper`` (see :class:`GraspConfig`)."""
    facets = Facets.of(part.mesh)
    rng = np.random.default_rng(config.seed)
    p, fp = sample_facets(facets, config.spacing, config.edge_margin, config.max_per_facet, rng)
    n = facets.normal[fp]
    q, fq, ok = _opposite(part, facets, p, n, config)
    p, fp, n, q, fq = p[ok], fp[ok], n[ok], q[ok], fq[ok]
    width = np.linalg.norm(q - p, axis=1)
    centre = (p + q) / 2
    keep = (
        (width >= config.min_width)
        & (width <= gripper.stroke - 2 * OPEN_MARGIN)
        & (np.linalg.norm(centre - part.com, axis=1) <= config.max_com_distance)
        & (fp < fq)
    )
    p, q, fp, fq, n, width, centre = (a[keep] for a in (p, q, fp, fq, n, width, centre))
    T = _frames(-n, centre, config.approaches)
    k = config.approaches
    grasps = GraspSet(
        part.name,
        T,
        np.repeat(width, k),
        np.repeat(np.stack([p, q], axis=1), k, axis=0),
        np.repeat(np.stack([fp, fq], axis=1), k, axis=0),
    )
    free = hands_free(gripper, grasps.T_part_tcp, grasps.width, ConvexSet(part.pieces))[0]
    log.info(
        "%s: %d contact pairs, %d grasps, %d clear of the part", part.name, len(p), len(grasps), free.sum()
    )
    return grasps.subset(free)


def _opposite(part: Part, facets: Facets, p: Array, n: Array, config: GraspConfig):
    """The far contact across the part from each ``p`` along ``-n``: the last surface crossing,
    on a facet anti-parallel to p's and at least ``edge_margin`` inside it."""
    mesh = part.mesh
    origins = p + n * 1e-4
    loc, ray, tri = mesh.ray.intersects_location(origins, -n, multiple_hits=True)
    dist = np.einsum("ij,ij->i", loc - origins[ray], -n[ray])
    q = np.zeros_like(p)
    face = np.full(len(p), -1)
    best = np.full(len(p), -np.inf)
    for r, d, x, t in zip(ray, dist, loc, tri, strict=True):  # hits, a few per ray
        if d > best[r]:
            best[r], q[r], face[r] = d, x, t
    ok = face >= 0
    cos_tol = np.cos(np.radians(config.normal_tol_deg))
    ok[ok] = np.einsum("ij,ij->i", mesh.face_normals[face[ok]], n[ok]) <= -cos_tol
    fq = np.where(ok, facets.face_facet[np.maximum(face, 0)], -1)
    for f in np.unique(fq[ok]):
        sel = np.flatnonzero(ok & (fq == f))
        ok[sel] = facets.margin(int(f), q[sel]) >= config.edge_margin
    return q, fq, ok


def _frames(closing: Array, centre: Array, approaches: int) -> Array:
    """TCP frames ``(n * approaches, 4, 4)``: y along each closing axis, x turned about it."""
    base = frames_along(closing)  # z along the closing axis
    theta = 2 * np.pi * np.arange(approaches) / approaches
    u, v = base[:, :, 0], base[:, :, 1]
    x = np.cos(theta)[None, :, None] * u[:, None] + np.sin(theta)[None, :, None] * v[:, None]
    y = np.broadcast_to(closing[:, None], x.shape)
    z = np.cross(x, y)
    R = np.stack([x, y, z], axis=-1).reshape(-1, 3, 3)
    return make_pose(R, np.repeat(centre, approaches, axis=0))
