"""A task file from a product: every part's mesh recentred on its box and written in metres,
the assembly order and removal directions from the blocking graph, and start poses on stable
placements (those given, else each part's most upright one), laid out on the table in front of
the robot (the base on the left, the parts the other hand fetches on the right). Comments say
what was inferred."""

from __future__ import annotations

import json
import re
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

from ..files import write_text_atomically
from ..geometry import Array, matrix_to_rpy, rotation_onto
from ..parts import Decomposition, decompose_all, read_part_mesh, resting_faces, save_pieces
from ..precedence import AssemblyOrder, BlockingGraph, Product, insert_distance
from ._reach import Headroom, ReachMap

#: Where the base starts on the table, table frame [m] (the left hand's side).
BASE_XY = (0.30, 0.18)
#: The other parts start in rows from here towards -y (the right hand's side) [m].
ROW_START = (0.22, -0.16)
#: The rows end here along x [m]; then a new row starts further towards -y.
ROW_END_X = 0.44
#: Free space between parts on the table [m].
GAP = 0.03


@dataclass(frozen=True)
class InitTask:
    text: str
    """The task file (TOML) with comments."""
    meshes: dict[str, trimesh.Trimesh]
    """Part name -> its mesh in its own frame [m], to write as ``<folder>/<name>.ply``."""
    in_reach: bool = False
    """Whether every start position lies where its arm reaches it from above."""


def part_names(product: Product) -> list[str]:
    """Names from the file stems, made identifiers (``0`` -> ``part0``)."""
    out = []
    for n in product.names:
        name = re.sub(r"\W", "_", n)
        out.append(name if name[:1].isalpha() else f"part{name}")
    return out


def as_read(mesh: trimesh.Trimesh) -> trimesh.Trimesh:
    """``mesh`` written as binary PLY and read back as the task loader reads it."""
    data = mesh.export(file_type="ply", encoding="binary")
    assert isinstance(data, bytes)
    return trimesh.load_mesh(trimesh.util.wrap_as_stream(data), file_type="ply", process=True)


def upright_rotation(mesh: trimesh.Trimesh) -> Array:
    """``(3, 3)`` rotation onto the part's stable resting face nearest to its pose in the
    product (so a part modelled upright starts upright)."""
    mesh = as_read(mesh)  # the resting faces the task's loader will find
    rest = resting_faces(mesh, np.asarray(mesh.center_mass))
    if len(rest.normals) == 0:
        return np.eye(3)
    down = np.array([0.0, 0.0, -1.0])
    return rotation_onto(rest.normals[int(np.argmax(rest.normals @ down))], down)


def layout(footprints: list[Array]) -> list[Array]:
    """Table positions ``(2,)`` [m] for parts with ``(2,)`` footprints: the first at
    :data:`BASE_XY`, the rest in rows from :data:`ROW_START`."""
    out = [np.array(BASE_XY)]
    x, y = ROW_START
    row_depth = 0.0
    for f in footprints[1:]:
        if x + f[0] > ROW_END_X and row_depth > 0:
            x, y, row_depth = ROW_START[0], y - row_depth - GAP, 0.0
        out.append(np.array([x + f[0] / 2, y - f[1] / 2]))
        x += f[0] + GAP
        row_depth = max(row_depth, float(f[1]))
    return out


def reach_layout(
    footprints: list[Array],
    reach: tuple[ReachMap, ReachMap],
    heights: list[float] | None = None,
    headroom: Headroom | None = None,
) -> list[Array] | None:
    """:func:`layout` within reach: every footprint's corners where its arm (``reach``: the
    holding arm's for the first part, the other's for the rest) reaches from above, and, given
    the parts' ``heights`` [m] and the ``headroom`` under the robot at home, each part
    :data:`HEADROOM_GAP` below the robot. The base at the reached spot nearest :data:`BASE_XY`;
    each other part at the first spot in reading order (rows from :data:`ROW_START` towards +x,
    up to :data:`ROW_END_X`, then towards -y, on a :data:`LAYOUT_STEP` grid) that is reached and
    :data:`GAP` from every part before it. ``None`` when some part has no such spot."""

    def under_robot(centres: Array, k: int) -> np.ndarray:
        if headroom is None or heights is None:
            return np.ones(len(centres), dtype=bool)
        return headroom.under(centres, footprints[k]) >= heights[k] + HEADROOM_GAP

    cells = reach[0].cells
    fits = reach[0].holds(cells, footprints[0]) & under_robot(cells, 0)
    if not fits.any():
        return None
    near = np.linalg.norm(cells - np.array(BASE_XY), axis=1)
    out = [cells[int(np.argmin(np.where(fits, near, np.inf)))]]
    x0 = np.arange(ROW_START[0], ROW_END_X + 1e-9, LAYOUT_STEP)  # a footprint's -x edge
    y0 = ROW_START[1] - np.arange(0.0, ROWS_DEPTH + 1e-9, LAYOUT_STEP)  # its +y edge
    corner = np.stack(np.meshgrid(x0, y0, indexing="xy"), axis=-1).reshape(-1, 2)  # reading order
    for k, size in enumerate(footprints[1:], start=1):
        f = np.asarray(size, dtype=float)
        centre = corner + np.array([f[0] / 2, -f[1] / 2])
        ok = (corner[:, 0] + f[0] <= ROW_END_X + 1e-9) & reach[1].holds(centre, f) & under_robot(centre, k)
        for c, g in zip(out[1:], footprints[1:k], strict=True):  # apart along x or along y
            ok &= np.any(np.abs(centre - c) >= (f + g) / 2 + GAP, axis=1)
        if not ok.any():
            return None
        out.append(centre[int(np.argmax(ok))])
    return out


#: A part at rest stays this far [m] below the robot at home.
HEADROOM_GAP = 0.01
#: The grid [m] a part's position is chosen on, and how far towards -y its rows go [m].
LAYOUT_STEP = 0.01
ROWS_DEPTH = 0.3


def _margin(order: AssemblyOrder) -> str:
    m = order.gravity_margin_deg
    return "" if np.isnan(m) else f" (gravity margin {m:.1f} deg)"


def _vec(v, decimals: int = 4) -> str:
    """A TOML array of numbers (``decimals`` decimals)."""
    return (
        "[" + ", ".join(f"{round(float(x), decimals) + 0.0:.{decimals}f}" for x in v) + "]"
    )  # + 0.0: no -0.0


#: Decimals of the assembled poses [m] and removal directions a task file is written with: 0.1 µm,
#: so parts that touch in the CAD still only touch (at 0.1 mm, touching faces overlapped).
EXACT = 7


@dataclass(frozen=True)
class TaskHeader:
    """What a written task file says of itself."""

    name: str
    meshes_folder: str
    """The folder of its meshes, relative to the file."""
    description: str | None = None
    """One line on the product (``None``: its parts' names)."""
    robot: str = "nextage"
    threshold_deg: float = 90.0
    """The gravity threshold of every step [deg]."""
    cones: bool = False
    """Every free direction of each loose part kept from gravity (``[gravity] cones``)."""
    threshold_note: str = ""
    """Where the threshold comes from (a comment on its line)."""
    step_thresholds: tuple[tuple[str, float, str], ...] = ()
    """(part, threshold [deg], why) for the steps written with their own threshold."""


@dataclass(frozen=True)
class _Starts:
    """Every part's start pose on the table: rotation (table frame), position, and whether the
    positions are in the arms' reach (else laid out in rows)."""

    turn: dict[int, Array]
    where: dict[int, Array]
    lift: dict[int, float]
    in_reach: bool


def task_text(
    product: Product,
    graph: BlockingGraph,
    order: AssemblyOrder,
    header: TaskHeader,
    *,
    rotations: dict[str, Array] | None = None,
    others: list[AssemblyOrder] | tuple[AssemblyOrder, ...] = (),
    reach: tuple[ReachMap, ReachMap] | None = None,
    headroom: Headroom | None = None,
) -> InitTask:
    """The task file of ``product`` in ``order`` (``others``: the next best orders, listed in
    comments); start rotations (table frame, by part name) from ``rotations`` where given, else
    each part's most upright stable placement; start positions in the reach ``(holding arm,
    other arm)`` of the arm that fetches each part where given (and below the robot at home,
    given its ``headroom``), else in rows."""
    names = part_names(product)
    centres = [np.asarray(m.bounds.mean(axis=0)) for m in product.meshes]
    own = part_meshes(product)
    starts = _start_poses(order, names, own, rotations or {}, reach, headroom)
    lines = _header_lines(product, graph, order, header, others, bool(rotations), starts.in_reach)
    for i in order.parts:
        lines += _part_lines(names[i], header.meshes_folder, starts.turn[i], starts.where[i], starts.lift[i])
    given = {part: (deg, why) for part, deg, why in header.step_thresholds}
    for k, step in enumerate(order.steps, start=1):
        name = names[step.part]
        lines += _step_lines(k, name, step, centres[step.part] - centres[order.base], graph)
        if name in given:
            lines.append(f"threshold_deg = {given[name][0]:g}  # {given[name][1]}")
    return InitTask("\n".join(lines) + "\n", own, in_reach=starts.in_reach)


def part_meshes(product: Product) -> dict[str, trimesh.Trimesh]:
    """Part name -> its mesh in its own frame: the product's, recentred on its box [m]."""
    out = {}
    for name, m in zip(part_names(product), product.meshes, strict=True):
        mesh = m.copy()
        mesh.apply_translation(-np.asarray(m.bounds.mean(axis=0)))
        out[name] = mesh
    return out


def _start_poses(order, names, own, chosen, reach, headroom) -> _Starts:
    parts = order.parts
    turn = {i: chosen[names[i]] if names[i] in chosen else upright_rotation(own[names[i]]) for i in parts}
    turned = {i: own[names[i]].vertices @ turn[i].T for i in parts}
    footprints = [np.ptp(turned[i], axis=0)[:2] for i in parts]
    lift = {i: -float(turned[i][:, 2].min()) for i in parts}  # resting on the table top
    heights = [float(np.ptp(turned[i][:, 2])) for i in parts]
    spots = reach_layout(footprints, reach, heights, headroom) if reach is not None else None
    where = dict(zip(parts, spots or layout(footprints), strict=True))
    return _Starts(turn, where, lift, spots is not None)


def _header_lines(
    product, graph, order, header: TaskHeader, others, ranked: bool, in_reach: bool
) -> list[str]:
    """The comments on what was inferred, the task's name, robot, description and threshold."""
    names, base = part_names(product), order.base
    touching = [f"{names[i]}-{names[j]}" for i, j in np.argwhere(np.triu(graph.contacts))]
    description = header.description or f"{len(product)} parts from CAD ({', '.join(names)})"
    lines = [
        f"# Made by `dualasm init` from {len(product)} meshes in assembled pose "
        f"({', '.join(f.name for f in product.files)}).",
        *(f"# {note}" for note in product.notes),
        f"# Contacts: {', '.join(touching) or 'none'}.",
        f"# Order (a disassembly search over {len(graph.directions)} directions, reversed): "
        + " -> ".join(names[i] for i in order.parts)
        + f"; the base is {names[base]}{_margin(order)}.",
    ]
    if others:
        lines += [
            f"# Next orders onto {names[base]}, best first (`dualasm plan --orders K` plans this one,",
            "# then the next K - 1 until one plans):",
            *(
                f"#   {k}. {' -> '.join(names[i] for i in o.parts)}{_margin(o)}"
                for k, o in enumerate(others, start=2)
            ),
        ]
    if ranked:
        lines += [
            "# Start poses: each part on the stable placement leaving it the most grasps that work at",
            "# the start and in the assembly (for the base: clear of every later insertion too);",
        ]
    else:
        lines.append("# Start poses: each part on its most upright stable placement;")
    if in_reach:
        lines += [
            "# the base on the left, the others in rows on the right, each where its arm reaches it from",
            "# above (measured by IK) and below its arm at home. Explicit values you write here win.",
        ]
    else:
        lines += [
            "# the base on the left, the others in rows on the right (they do not all fit where the",
            "# arms reach from above: some may be out of reach). Explicit values you write here win.",
        ]
    return [
        *lines,
        f"name = {json.dumps(header.name)}",
        f"robot = {json.dumps(header.robot)}",
        f"description = {json.dumps(description)}",
        "",
        "[gravity]",
        f"threshold_deg = {header.threshold_deg:g}"
        + (f"  # {header.threshold_note}" if header.threshold_note else ""),
        *(["cones = true  # every free direction of each loose part, from the meshes"] * header.cones),
    ]


def _part_lines(name: str, meshes_folder: str, turn: Array, xy: Array, lift: float) -> list[str]:
    rpy = np.degrees(matrix_to_rpy(turn))
    return [
        "",
        "[[parts]]",
        f'name = "{name}"',
        f'mesh = "{meshes_folder}/{name}.ply"',
        f'pieces = "{meshes_folder}/{name}_pieces.npz"',
        f"start = {{ xyz = {_vec([xy[0], xy[1], lift])}, rpy_deg = {_vec(np.round(rpy, 2))} }}",
    ]


def _step_lines(k: int, name: str, step, offset: Array, graph: BlockingGraph) -> list[str]:
    return [
        "",
        f"# step {k}: {name} is free of the parts before it along {len(step.free)} of "
        f"{len(graph.directions)} directions; the removal: the free axis (else direction) farthest from "
        "every blocked one",
        "[[steps]]",
        f'part = "{name}"',
        f"pose = {{ xyz = {_vec(offset, EXACT)}, rpy_deg = [0.0, 0.0, 0.0] }}",
        f"removal = {_vec(step.removal, EXACT)}",
        f"insert_distance = {insert_distance(step.depth):.4f}",
    ]


def write_meshes(meshes: dict[str, trimesh.Trimesh], folder: Path) -> dict[str, trimesh.Trimesh]:
    """Write each part's mesh to ``folder/NAME.ply`` (binary, metres); the meshes as read back,
    as the task loader reads them."""
    folder.mkdir(parents=True, exist_ok=True)
    for name, mesh in meshes.items():
        mesh.export(folder / f"{name}.ply", encoding="binary")
    return {name: read_part_mesh(folder / f"{name}.ply") for name in meshes}


def early_decomposition(product: Product, folder: Path) -> Decomposition:
    """The convex decomposition :func:`write_init` makes of ``product``'s concave parts, begun in
    worker processes now (their meshes written to ``folder``), for other work to go on meanwhile."""
    written = write_meshes(part_meshes(product), folder)
    return Decomposition([m for m in written.values() if not m.is_convex], early=True)


def decomposition_note(done: int, total: int) -> str:
    """What the decomposition's progress reads as."""
    return f"convex pieces (CoACD, once per shape: cached after): {done} of {total} new shapes decomposed"


def write_init(
    task: InitTask,
    out: Path,
    meshes_folder: Path,
    *,
    decompose: bool = True,
    doing: Callable[[str], None] | None = None,
) -> None:
    """Write the meshes (binary PLY, metres) and their convex pieces (decomposed from the meshes
    as written, once per shape; with ``decompose`` false, each mesh's convex hull, for checks
    that need no collision geometry), then the task file. ``doing(text)`` hears how the
    decomposition goes."""
    written = write_meshes(task.meshes, meshes_folder)
    concave = [name for name, m in written.items() if not m.is_convex]
    if decompose:
        meshes = [written[n] for n in concave]
        progress = None if doing is None else lambda done, total: doing(decomposition_note(done, total))
        pieces = dict(zip(concave, decompose_all(meshes, progress=progress), strict=True))
    else:
        pieces = {name: [written[name].convex_hull] for name in concave}
    for name, mesh in written.items():
        save_pieces(meshes_folder / f"{name}_pieces.npz", pieces.get(name, [mesh]))
    write_text_atomically(out, task.text)
