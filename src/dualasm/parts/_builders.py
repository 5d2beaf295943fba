"""Procedural part builders. Each returns ``(mesh, convex pieces)`` in the part frame:
origin at the centre of the part's bottom face, z up, so a part at z = 0 rests on the table.
Sizes default to what a parallel gripper of 0.085 m stroke can hold."""

from __future__ import annotations

import inspect
from collections.abc import Callable, Mapping, Sequence

import numpy as np
import trimesh

from ..errors import DualasmError, did_you_mean
from ._shapes import box, difference, frame_z_to, prism, regular_polygon, ring_pieces, union

Built = tuple[trimesh.Trimesh, list[trimesh.Trimesh]]


def _centred_box(size: Sequence[float], z0: float = 0.0) -> trimesh.Trimesh:
    sx, sy, sz = size
    return box([-sx / 2, -sy / 2, z0], [sx / 2, sy / 2, z0 + sz])


def block(size: Sequence[float] = (0.03, 0.03, 0.03)) -> Built:
    """A box of ``size`` (x, y, z) [m]."""
    piece = _centred_box(size)
    return piece.copy(), [piece]


def plate(size: Sequence[float] = (0.08, 0.07, 0.012)) -> Built:
    """A flat plate of ``size`` (x, y, thickness) [m]."""
    return block(size)


def tray(
    size: Sequence[float] = (0.16, 0.07, 0.012),
    handle: Sequence[float] = (0.015, 0.05, 0.05),
) -> Built:
    """A plate of ``size`` (x, y, thickness) [m] with an upright handle of ``handle`` (x, y,
    height above the plate's bottom) [m] against its -x end, for a hand to hold it by."""
    sx, sy, sz = size
    hx, hy, hz = handle
    pieces = [
        box([-sx / 2, -sy / 2, 0.0], [sx / 2, sy / 2, sz]),
        box([-sx / 2 - hx, -hy / 2, 0.0], [-sx / 2, hy / 2, hz]),
    ]
    return union(pieces), pieces


def peg(size: Sequence[float] = (0.02, 0.02, 0.06)) -> Built:
    """A square peg of ``size`` (x, y, length) [m]."""
    return block(size)


def slot(
    size: Sequence[float] = (0.06, 0.06, 0.04),
    hole: Sequence[float] = (0.022, 0.022),
    depth: float = 0.03,
) -> Built:
    """A block of ``size`` [m] with a rectangular pocket ``hole`` (x, y) [m], ``depth`` [m] deep,
    open at the top: a bottom slab and four walls."""
    sx, sy, sz = size
    hx, hy = hole
    if not (0 < hx < sx and 0 < hy < sy and 0 < depth < sz):
        raise DualasmError(f"slot: hole {hole} x depth {depth} must fit inside size {size}")
    zb = sz - depth
    pieces = [
        box([-sx / 2, -sy / 2, 0], [sx / 2, sy / 2, zb]),
        box([-sx / 2, -sy / 2, zb], [-hx / 2, sy / 2, sz]),
        box([hx / 2, -sy / 2, zb], [sx / 2, sy / 2, sz]),
        box([-hx / 2, -sy / 2, zb], [hx / 2, -hy / 2, sz]),
        box([-hx / 2, hy / 2, zb], [hx / 2, sy / 2, sz]),
    ]
    pocket = box([-hx / 2, -hy / 2, zb], [hx / 2, hy / 2, sz + 0.01])
    return difference(_centred_box(size), pocket), pieces


def ring(
    across_flats: float = 0.036,
    thickness: float = 0.016,
    hole_radius: float = 0.0085,
    sides: int = 6,
    hole_sides: int = 24,
) -> Built:
    """A loose ring: a regular ``sides``-gon prism (planar outer facets for a parallel gripper)
    with a round hole of clear radius ``hole_radius`` [m] (a ``hole_sides``-gon whose inscribed
    circle has that radius). Clearance to a branch = hole_radius - branch radius."""
    r_out = across_flats / 2 / np.cos(np.pi / sides)
    if not 0 < hole_radius < across_flats / 2 - 1e-3:
        raise DualasmError(
            f"ring: hole_radius {hole_radius} must leave a wall inside across_flats {across_flats}"
        )
    outer = regular_polygon(r_out, sides, phase=np.pi / sides)
    pieces = ring_pieces(outer, hole_sides, hole_radius, 0.0, thickness)
    r_hole = hole_radius / np.cos(np.pi / hole_sides)
    bore = prism(regular_polygon(r_hole, hole_sides), -0.001, thickness + 0.001)
    return difference(prism(outer, 0.0, thickness), bore), pieces


def bearing(
    across_flats: float = 0.04, thickness: float = 0.015, hole_radius: float = 0.0105, sides: int = 8
) -> Built:
    """A bearing: an octagonal ring (see :func:`ring`)."""
    return ring(across_flats, thickness, hole_radius, sides)


def wheel(
    across_flats: float = 0.07, thickness: float = 0.02, hole_radius: float = 0.013, sides: int = 8
) -> Built:
    """A wheel: a wide octagonal ring that slides onto an axle (see :func:`ring`)."""
    return ring(across_flats, thickness, hole_radius, sides)


def _rod(radius: float, z0: float, z1: float, sides: int, T: np.ndarray | None = None) -> trimesh.Trimesh:
    return prism(regular_polygon(radius, sides), z0, z1, T)


def branched_base(
    size: Sequence[float] = (0.05, 0.05, 0.05),
    branches: Sequence[Mapping[str, object]] = (
        {"direction": [0, 0, 1], "length": 0.06},
        {"direction": [1, 0, 0], "length": 0.06},
    ),
    radius: float = 0.0075,
    sides: int = 16,
) -> Built:
    """A block of ``size`` [m] with cylindrical branches (``sides``-gon rods of circumradius
    ``radius`` [m]) starting at the block centre; each branch has a ``direction`` (part frame)
    and a ``length`` [m] from the centre, and may override ``radius``."""
    centre = np.array([0.0, 0.0, size[2] / 2])
    pieces = [_centred_box(size)]
    for i, branch in enumerate(branches):
        unknown = set(branch) - {"direction", "length", "radius"}
        if unknown:
            raise DualasmError(
                f"branched_base: branches[{i}]: unknown key(s) {sorted(unknown)}; "
                "valid: direction, length, radius"
            )
        d = np.asarray(branch.get("direction", (0, 0, 1)), dtype=float)
        if np.linalg.norm(d) < 1e-9:
            raise DualasmError(f"branched_base: branches[{i}].direction is zero; expected a direction")
        d = d / np.linalg.norm(d)
        r = float(branch.get("radius", radius))  # type: ignore[arg-type]
        length = float(branch.get("length", 0.06))  # type: ignore[arg-type]
        pieces.append(_rod(r, 0.0, length, sides, frame_z_to(d, centre)))
    return union(pieces), pieces


def shaft(
    base: Sequence[float] = (0.05, 0.05, 0.015), radius: float = 0.01, length: float = 0.07, sides: int = 8
) -> Built:
    """A square foot of size ``base`` [m] with an upright ``sides``-gon shaft of circumradius
    ``radius`` [m] and ``length`` [m] above the foot."""
    pieces = [_centred_box(base), _rod(radius, base[2], base[2] + length, sides)]
    return union(pieces), pieces


def axle(
    base: Sequence[float] = (0.05, 0.05, 0.04),
    radius: float = 0.012,
    length: float = 0.024,
    bore_radius: float = 0.0065,
    bore_depth: float = 0.016,
    sides: int = 8,
) -> Built:
    """A foot of size ``base`` [m] with an upright axle (``sides``-gon, circumradius ``radius``,
    ``length`` above the foot [m]) whose tip has a bore for a bolt (clear radius
    ``bore_radius``, ``bore_depth`` deep [m])."""
    z_top = base[2] + length
    z_bore = z_top - bore_depth
    if not base[2] < z_bore:
        raise DualasmError(f"axle: bore_depth {bore_depth} must be shorter than length {length}")
    outer = regular_polygon(radius, sides)
    pieces = [
        _centred_box(base),
        prism(outer, base[2], z_bore),
        *ring_pieces(outer, 16, bore_radius, z_bore, z_top),
    ]
    solid = union([_centred_box(base), prism(outer, base[2], z_top)])
    bore = prism(regular_polygon(bore_radius / np.cos(np.pi / 16), 16), z_bore, z_top + 0.001)
    return difference(solid, bore), pieces


def bolt(
    head_across_flats: float = 0.026,
    head_height: float = 0.006,
    shank_radius: float = 0.006,
    shank_length: float = 0.015,
    sides: int = 6,
) -> Built:
    """A bolt resting on its hexagonal head, shank up: head ``head_across_flats`` x ``head_height``,
    shank a hexagon (flat faces for the fingers) of circumradius ``shank_radius`` and
    ``shank_length`` [m]."""
    r_head = head_across_flats / 2 / np.cos(np.pi / sides)
    pieces = [
        prism(regular_polygon(r_head, sides, phase=np.pi / sides), 0.0, head_height),
        _rod(shank_radius, head_height, head_height + shank_length, 6),
    ]
    return union(pieces), pieces


BUILDERS: dict[str, Callable[..., Built]] = {
    f.__name__: f
    for f in (block, plate, tray, peg, slot, ring, bearing, wheel, branched_base, shaft, axle, bolt)
}


def build(name: str, params: Mapping[str, object] | None = None) -> Built:
    """Run the builder ``name`` with ``params``; unknown builders or parameters are errors."""
    if name not in BUILDERS:
        raise DualasmError(f"builder {name!r} is unknown; {did_you_mean(name, BUILDERS)}")
    fn = BUILDERS[name]
    params = dict(params or {})
    accepted = inspect.signature(fn).parameters
    for key, value in params.items():
        if key not in accepted:
            raise DualasmError(
                f"builder {name!r}: parameter {key!r} is unknown; {did_you_mean(key, accepted)}"
            )
        _check_param(name, key, value, accepted[key].default)
    try:
        return fn(**params)
    except Exception as exc:  # a geometry library's own error for parameters that fit no solid
        raise DualasmError(f"builder {name!r}: parameters {params} make no solid ({exc})") from None


#: Sizes a builder takes, in metres: positive and at most this.
MAX_SIZE = 1.0


def _check_param(builder: str, key: str, value: object, default: object) -> None:
    """A size (a number or a vector of numbers, like its default) must be finite, positive and
    at most ``MAX_SIZE`` metres; a number of sides an integer from 3 to 256."""
    where = f"builder {builder!r}: {key}"

    def number(v: object) -> bool:
        return isinstance(v, int | float) and not isinstance(v, bool)

    if isinstance(default, bool):
        return
    if isinstance(default, int):
        if not (isinstance(value, int) and not isinstance(value, bool) and 3 <= value <= 256):
            raise DualasmError(f"{where}: found {value!r}; expected a whole number of sides from 3 to 256")
    elif isinstance(default, float):
        if not (number(value) and 0 < value <= MAX_SIZE):  # type: ignore[operator]
            raise DualasmError(f"{where}: found {value!r}; expected a size in metres in (0, {MAX_SIZE}]")
    elif isinstance(default, tuple) and all(isinstance(d, float) for d in default):
        ok = isinstance(value, list | tuple) and len(value) == len(default)
        if not (ok and all(number(v) and 0 < v <= MAX_SIZE for v in value)):  # type: ignore[union-attr,operator]
            raise DualasmError(
                f"{where}: found {value!r}; expected {len(default)} sizes in metres, each in (0, {MAX_SIZE}]"
            )
