"""Interference between two parts' meshes, measured and classified: tessellated curves and
press fits (a pin drawn as large as its hole, a thread drawn as a cylinder) reach a little into
their mates, where the parts only touch or are pressed together; a part largely inside another
is a real collision. The first two are contact (the blocking graph sweeps the pair past that
depth); the last cannot be an assembly and is refused, naming the pair, the depth and where."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh

from ..cache import Memo, content_key
from ..errors import DualasmError
from ..geometry import Array

#: Points sampled on each surface, besides its vertices (seeded).
SAMPLES = 3000
#: Interference up to this deep [m] is a press fit or tessellation: contact.
MAX_FIT_M = 1e-3
#: ... and up to this share of the smaller part's volume.
MAX_FIT_SHARE = 0.1
#: Parts sharing at most this volume [m^3] (0.001 mm^3) only touch.
TOUCHING_M3 = 1e-12


@dataclass(frozen=True)
class Interference:
    depth: float
    """How deep [m] either part's surface reaches into the other."""
    volume: float
    """The volume they share [m^3]."""
    where: Array
    """``(3,)`` the deepest point [m], the meshes' frame."""

    @property
    def kind(self) -> str:
        """``press fit`` (or tessellation: both are contact) or ``collision``."""
        return "collision" if self.depth > MAX_FIT_M else "press fit"


def interference(a: trimesh.Trimesh, b: trimesh.Trimesh) -> Interference | None:
    """How two closed meshes in one frame interfere (``None``: they do not); measured once per
    pair of shapes where they are (a command checks the same pair as it reads the product, sweeps
    its blocking graph and loads the task it wrote)."""
    lo, hi = np.maximum(a.bounds[0], b.bounds[0]), np.minimum(a.bounds[1], b.bounds[1])
    if np.any(hi <= lo):
        return None
    key = content_key(*(np.asarray(x) for m in (a, b) for x in (m.vertices, m.faces)))
    return _measured.get(key, lambda: _measure(a, b, lo, hi))


_measured: Memo[Interference | None] = Memo(256)


def _measure(a: trimesh.Trimesh, b: trimesh.Trimesh, lo: Array, hi: Array) -> Interference | None:
    shared = trimesh.boolean.intersection([a, b], engine="manifold")
    with np.errstate(invalid="ignore"):  # touching parts leave a degenerate intersection
        volume = float(shared.volume) if len(shared.faces) else 0.0
    if volume <= TOUCHING_M3:
        return None
    depth, where = 0.0, np.zeros(3)
    for mover, other in ((a, b), (b, a)):
        d, p = _deepest(mover, other, lo, hi)
        if d > depth:
            depth, where = d, p
    return Interference(depth, volume, where) if depth > 0.0 else None


def _deepest(mesh: trimesh.Trimesh, other: trimesh.Trimesh, lo: Array, hi: Array) -> tuple[float, Array]:
    """The deepest of ``mesh``'s surface points (vertices and samples) inside ``other``."""
    samples = trimesh.sample.sample_surface(mesh, SAMPLES, seed=0)[0]
    points = np.vstack([mesh.vertices, samples])
    points = points[np.all((points >= lo) & (points <= hi), axis=1)]
    if not len(points):
        return 0.0, np.zeros(3)
    inside = points[other.contains(points)]
    if not len(inside):
        return 0.0, np.zeros(3)
    _, distance, _ = trimesh.proximity.closest_point(other, inside)
    k = int(np.argmax(distance))
    return float(distance[k]), inside[k]


def check_fit(names: tuple[str, ...] | list[str], meshes: list[trimesh.Trimesh], where: str) -> dict:
    """Every pair's interference ``{(i, j): Interference}`` (``i < j``); a collision (deeper than
    :data:`MAX_FIT_M`, or sharing more than :data:`MAX_FIT_SHARE` of the smaller part) is an
    error naming the pair, the depth and the place."""
    out = {}
    for i in range(len(meshes)):
        for j in range(i + 1, len(meshes)):
            found = interference(meshes[i], meshes[j])
            if found is None:
                continue
            share = found.volume / max(min(meshes[i].volume, meshes[j].volume), 1e-18)
            if found.kind == "collision" or share > MAX_FIT_SHARE:
                at = ", ".join(f"{x * 1e3:.1f}" for x in found.where)
                raise DualasmError(
                    f"{where}: parts {names[i]!r} and {names[j]!r} collide: one reaches "
                    f"{found.depth * 1e3:.2f} mm into the other (at [{at}] mm), sharing "
                    f"{found.volume * 1e9:.1f} mm^3 ({share:.1%} of the smaller); expected them touching, "
                    f"or a press fit at most {MAX_FIT_M * 1e3:g} mm deep"
                )
            out[i, j] = found
    return out
