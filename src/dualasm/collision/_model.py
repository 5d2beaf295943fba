"""The robot's sphere model: spheres covering each link's collision geometry, and the link
pairs checked for self-collision (all but adjacent ones and those touching at home, as an
SRDF lists them). Built once per robot and cached on disk."""

from __future__ import annotations

import functools
import hashlib
import itertools
import json
import logging
from dataclasses import dataclass, field

import numpy as np
import trimesh

from ..cache import cache_dir, save_arrays
from ..geometry import Array, transform_points
from ..parts import cover_cylinder, cover_with_spheres
from ..robot import ROBOT_DATA, Robot, mount_key
from ._geometry import link_shapes
from ._hand import ConvexSet

log = logging.getLogger(__name__)
MODEL_VERSION = 3
#: The sphere models of the built-in robots, shipped so that a fresh install need not fit them
#: (about 2 s): the same files as the cache's.
SHIPPED = ROBOT_DATA


def model_file_name(robot: Robot) -> str:
    """The sphere model's file name: the robot's name and a digest of what the model depends on
    (its URDF, mounted grippers, home, fixed joints and the fitting's version)."""
    key = hashlib.sha256(
        robot.config.urdf.read_bytes()
        + json.dumps([MODEL_VERSION, robot.home.tolist(), sorted(robot.config.fixed.items())]).encode()
        + mount_key(robot.config).encode()
    ).hexdigest()[:16]
    return f"spheres-{robot.config.name}-{key}.npz"


@dataclass(frozen=True, eq=False)
class SphereModel:
    link: np.ndarray = field(repr=False)
    """``(S,)`` index into ``robot.links`` of each sphere's link."""
    centre: Array = field(repr=False)
    """``(S, 3)`` sphere centres in their link frames [m]."""
    radius: Array = field(repr=False)
    """``(S,)`` [m]"""
    disabled: tuple[tuple[str, str, str], ...]
    """Link pairs never checked against each other: (link_a, link_b, reason)."""
    links: tuple[str, ...]
    pieces: LinkPieces = field(repr=False)
    """Convex pieces of the links whose geometry is convex (boxes, cylinders, convex meshes)."""

    @classmethod
    def for_robot(cls, robot: Robot, *, use_cache: bool = True) -> SphereModel:
        """The sphere model of a robot, from the cache (or the models shipped for the built-in
        robots) when its URDF and config are unchanged."""
        path = cache_dir() / model_file_name(robot)
        if use_cache and not path.is_file() and (SHIPPED / path.name).is_file():
            path = SHIPPED / path.name
        if use_cache and str(path) in _LOADED and path.is_file():
            return _LOADED[str(path)]  # read once per process: every plan asks for it
        if use_cache and path.is_file():
            data = np.load(path, allow_pickle=False)
            disabled = tuple(tuple(row) for row in data["disabled"].tolist())
            loaded = cls(
                data["link"],
                data["centre"],
                data["radius"],
                disabled,
                robot.links,
                LinkPieces.from_shapes(robot),
            )
            _LOADED[str(path)] = loaded
            return loaded
        model = cls.build(robot)
        if use_cache:
            save_arrays(
                path,
                {
                    "link": model.link,
                    "centre": model.centre,
                    "radius": model.radius,
                    "disabled": np.array(model.disabled, dtype=str).reshape(-1, 3),
                },
            )
        return model

    @classmethod
    def build(cls, robot: Robot) -> SphereModel:
        log.info("fitting spheres to the collision geometry of %s", robot.config.name)
        links, centres, radii = [], [], []
        for shape in link_shapes(robot.config):
            if shape.kind == "cylinder":
                c, r = cover_cylinder(*shape.size)
            elif shape.kind == "sphere":
                c, r = np.zeros((1, 3)), np.array(shape.size[:1])
            else:
                c, r = cover_with_spheres(shape.mesh)
            links.append(np.full(len(r), robot.tree.link_index(shape.link)))
            centres.append(transform_points(shape.T_link_shape, c))
            radii.append(r)
        link, centre, radius = np.concatenate(links), np.concatenate(centres), np.concatenate(radii)
        disabled = _disabled_pairs(robot, link, centre, radius)
        return cls(link, centre, radius, disabled, robot.links, LinkPieces.from_shapes(robot))

    def link_pairs(self) -> list[tuple[int, int]]:
        """Enabled self-collision link pairs (indices into ``links``)."""
        return list(self._link_pairs)

    @functools.cached_property
    def _link_pairs(self) -> tuple[tuple[int, int], ...]:  # every checker asks: found once
        off = {frozenset((a, b)) for a, b, _ in self.disabled}
        present = sorted(set(self.link.tolist()))
        return tuple(
            (a, b)
            for a, b in itertools.combinations(present, 2)
            if frozenset((self.links[a], self.links[b])) not in off
        )

    def world_centres(self, Ts_world_link: Array) -> Array:
        """Sphere centres ``(n, S, 3)`` for link poses ``(n, n_links, 4, 4)``."""
        T = Ts_world_link[:, self.link]
        return np.einsum("nsij,sj->nsi", T[..., :3, :3], self.centre) + T[..., :3, 3]


#: Sphere models read from the cache folder in this process, by file.
_LOADED: dict[str, SphereModel] = {}


@dataclass(frozen=True, eq=False)
class LinkPieces:
    """Convex pieces attached to links, as half-space sets in the link frame. A cylinder is
    the prism of the polygon circumscribing it, so the piece contains the shape."""

    link: np.ndarray = field(repr=False)
    """``(K,)`` link index of each piece."""
    planes: Array = field(repr=False)
    """``(H, 4)`` unit normal and offset, link frame: inside where n·x <= d."""
    start: np.ndarray = field(repr=False)
    """``(K + 1,)`` piece k owns planes ``start[k]:start[k + 1]``."""
    centre: Array = field(repr=False)
    """``(K, 3)`` bounding-sphere centres, link frame."""
    radius: Array = field(repr=False)
    volume: Array = field(repr=False)
    """``(n_links,)`` total piece volume per link [m^3] (0: the link has no convex piece)."""
    vertices: Array = field(repr=False)
    """``(V, 3)`` piece vertices, link frame; piece k owns ``vstart[k]:vstart[k + 1]``."""
    vstart: np.ndarray = field(repr=False)

    @classmethod
    def from_shapes(cls, robot: Robot) -> LinkPieces:
        links, meshes = [], []
        for shape in link_shapes(robot.config):
            piece = _convex_piece(shape)
            if piece is not None:
                links.append(robot.tree.link_index(shape.link))
                meshes.append(piece.apply_transform(shape.T_link_shape))
        volume = np.zeros(len(robot.links))
        np.add.at(volume, np.array(links, dtype=np.int64), [m.volume for m in meshes])
        packed = ConvexSet(meshes)
        return cls(
            np.array(links, dtype=np.int64),
            packed.planes,
            packed.plane_start,
            packed.centre,
            packed.radius,
            volume,
            packed.vertices,
            packed.vertex_start,
        )


def _convex_piece(shape) -> trimesh.Trimesh | None:
    if shape.kind == "box":
        return shape.mesh.copy()
    if shape.kind == "cylinder":
        r, h = shape.size
        sides = 16
        return trimesh.creation.cylinder(r / np.cos(np.pi / sides), h, sections=sides)
    if shape.kind == "mesh" and shape.mesh.is_convex:
        return shape.mesh.copy()
    if shape.kind == "mesh" and _hull_of(shape.mesh):
        return shape.mesh.convex_hull  # the same solid, within what trimesh calls convex
    return None  # spheres are exact as spheres; concave meshes stay spheres


#: A closed mesh whose convex hull is at most this much larger than it counts as convex (the
#: Panda's collision meshes are their hulls, yet trimesh's strict test calls them concave).
HULL_SLACK = 1e-3


def _hull_of(mesh: trimesh.Trimesh) -> bool:
    """Is a closed mesh its own convex hull, to :data:`HULL_SLACK` of its volume?"""
    if not mesh.is_watertight or mesh.volume <= 0:
        return False
    return bool(mesh.convex_hull.volume <= mesh.volume * (1.0 + HULL_SLACK))


def _disabled_pairs(robot: Robot, link, centre, radius) -> tuple[tuple[str, str, str], ...]:
    tree = robot.tree
    names = robot.links
    out: dict[frozenset, str] = {}
    # adjacent: joined by a joint; bodies welded by fixed joints count as one body
    body = np.arange(len(names))
    for i in range(1, len(names)):
        if tree.kind[i] == 0:
            body[i] = body[tree.parent[i]]
    for i in range(1, len(names)):
        p = tree.parent[i]
        for a in np.flatnonzero(body == body[i]):
            for b in np.flatnonzero(body == body[p]):
                if a != b:
                    out.setdefault(frozenset((names[a], names[b])), "adjacent")
    # touching at the home configuration (by the spheres the fast checker uses)
    Ts = robot.fk(robot.home)
    c = np.einsum("sij,sj->si", Ts[0, link, :3, :3], centre) + Ts[0, link, :3, 3]
    d = np.linalg.norm(c[:, None] - c[None], axis=-1) - radius[:, None] - radius[None]
    for s, t in zip(*np.nonzero(d < 0), strict=True):
        if link[s] < link[t]:
            out.setdefault(frozenset((names[link[s]], names[link[t]])), "touching at home")
    return tuple(sorted((*sorted(pair), reason) for pair, reason in out.items()))
