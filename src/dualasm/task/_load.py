"""Loading a task file (TOML, DESIGN §5) into a validated ``Task``."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

from ..cache import Memo, content_key
from ..errors import DualasmError, did_you_mean
from ..files import builtin_task_files, read_toml
from ..geometry import DIRECTION_SETS, tolerances
from ..parts import DEFAULT_DENSITY, Part, check_fit, decompose_all, read_part_mesh, read_pieces
from ..toml_reader import Reader
from ._checks import check_no_overlap, check_stable, settle
from ._model import ARMS, Step, Task, TaskPart

TOP_KEYS = {"name", "robot", "description", "holding_arm", "gravity", "space", "parts", "steps"}
PART_KEYS = {
    "name",
    "mesh",
    "mesh_scale",
    "pieces",
    "decompose_threshold",
    "builder",
    "params",
    "mass",
    "density",
    "start",
    "grasps",
}
#: CoACD's concavity threshold (relative to a part's size) unless a part sets its own.
DEFAULT_DECOMPOSE_THRESHOLD = 0.05
STEP_KEYS = {"part", "pose", "removal", "insert_distance", "threshold_deg"}
DEFAULT_INSERT_DISTANCE = 0.04
#: What a part of a product a two-armed robot assembles can be: mass [kg], density [kg/m^3]
#: (osmium is 22,600), size [m], insertion length [m].
MAX_MASS = 50.0
MAX_DENSITY = 25_000.0
MAX_PART_SIZE = 1.0
MAX_INSERT_DISTANCE = 0.5


def builtin_tasks() -> dict[str, Path]:
    """Built-in task names and their files."""
    return builtin_task_files()


def resolve_task(name_or_path: str | Path) -> Path:
    """A task file path from a built-in name or a path."""
    path = Path(name_or_path)
    if path.is_file():
        return path
    builtins = builtin_tasks()
    if str(name_or_path) in builtins:
        return builtins[str(name_or_path)]
    if path.suffix == ".toml" or "/" in str(name_or_path):
        raise DualasmError(f"{path}: task file not found")
    raise DualasmError(
        f"{name_or_path!r} is neither a task file nor a built-in task; "
        f"{did_you_mean(str(name_or_path), builtins)}"
    )


def load_task(name_or_path: str | Path) -> Task:
    """Read and validate a task file (or a built-in task by name). Removal directions the file
    leaves to the meshes are not worked out here (``Task.pending``): the planner works them out,
    or ``precedence.with_inferred_removals``."""
    path = resolve_task(name_or_path)
    return parse_task(read_toml(path), path)


def parse_task(data: dict, path: Path) -> Task:
    """Validate parsed TOML ``data`` read from ``path`` (relative mesh paths resolve against it)."""
    top = Reader(path, "", data)
    top.check_keys(TOP_KEYS)
    gravity = top.sub("gravity", {})
    gravity.check_keys({"threshold_deg", "cones"})
    threshold = gravity.number("threshold_deg", 90.0, lo=0.0, hi=180.0)
    cones = gravity.get("cones", bool, False)
    holding = top.get("holding_arm", str, None)
    if holding is not None and holding not in ARMS:
        raise top.error("holding_arm", holding, "'left' or 'right'")

    space = _parse_space(top.sub("space", {}))
    parts = _parse_parts(top, path.parent)
    steps = _parse_steps(top, [p.name for p in parts], threshold)
    by_name = {p.name: p.part for p in parts}
    assembled = [parts[0].name, *(s.part for s in steps)]
    check_fit(  # touching, tessellation and press fits are fine; a collision is not
        assembled,
        [
            by_name[n].mesh.copy().apply_transform(T)
            for n, T in zip(assembled, [np.eye(4)] + [s.T_asm_part for s in steps], strict=True)
        ],
        f"{path}: steps, at their assembled poses",
    )
    check_no_overlap(
        [p.part for p in parts],
        [p.T_table_start for p in parts],
        f"{path}: parts[].start",
        "at their start poses",
    )
    task = Task(
        name=top.get("name", str, path.stem),
        description=top.get("description", str, ""),
        robot=_robot_path(top.get("robot", str, "nextage"), path.parent),
        parts=tuple(parts),
        steps=tuple(steps),
        threshold_deg=threshold,
        holding_arm=holding,
        source=path,
        space=space,
        cones=cones,
        pending=any("removal" in s.inferred for s in steps),
    )
    return task


def _parse_space(r: Reader) -> dict:
    """The ``[space]`` table: the assembly poses this task needs: their orientation set and
    spins, and the box of positions (``center``, ``half_extent`` [m], ``positions``)."""
    r.check_keys({"orientations", "spins", "center", "half_extent", "positions"})
    out: dict = {}
    if "center" in r.table:
        out["center"] = tuple(float(v) for v in r.vector("center"))
    if "half_extent" in r.table:
        half = r.vector("half_extent")
        if not np.all((half >= 0) & (half <= 1)):
            raise r.error("half_extent", half.tolist(), "three half sizes in [0, 1] m")
        out["half_extent"] = tuple(float(v) for v in half)
    if "positions" in r.table:
        n = r.get("positions", int)
        if not 1 <= n <= 1000:
            raise r.error("positions", n, "an integer in [1, 1000]")
        out["positions"] = n
    if "orientations" in r.table:
        name = r.get("orientations", str)
        if name not in DIRECTION_SETS:
            raise r.error("orientations", name, f"one of {', '.join(DIRECTION_SETS)}")
        out["orientations"] = name
    if "spins" in r.table:
        spins = r.get("spins", int)
        if not 1 <= spins <= 72:
            raise r.error("spins", spins, "an integer in [1, 72]")
        out["spins"] = spins
    return out


def _robot_path(value: str, folder: Path) -> str:
    """A robot config path is relative to the task file; a built-in robot is a bare name."""
    candidate = folder / value
    return str(candidate.resolve()) if value.endswith(".toml") and candidate.is_file() else value


def _parse_parts(top: Reader, folder: Path) -> list[TaskPart]:
    rows = top.items("parts")
    if len(rows) < 2:
        raise top.error("parts", f"{len(rows)} part(s)", "at least two [[parts]] tables")
    specs = [_read_part(r, folder, rows[:k]) for k, r in enumerate(rows)]
    _decompose(specs)  # every mesh that needs it, at once
    out: list[TaskPart] = []
    for r, spec in zip(rows, specs, strict=True):
        part = spec.part()
        T = settle(part, r.pose("start"), f"{top.file}: {r.path('start')}")
        check_stable(part, T, f"{top.file}: {r.path('start')}")
        out.append(TaskPart(part=part, T_table_start=T, grasps=_grasp_settings(r), **spec.entry))
    return out


def _grasp_settings(r: Reader) -> dict:
    """A part's ``grasps`` table: numbers by name (which names and values the grasp synthesis
    takes is checked where it runs)."""
    g = r.sub("grasps", {})
    out = {}
    for key, value in g.table.items():
        if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
            raise g.error(key, value, "a finite number")
        out[key] = value
    return out


@dataclass
class _PartSpec:
    """A ``[[parts]]`` row read: its mesh (and pieces, once known) or its builder."""

    name: str
    mass: float | None
    density: float
    entry: dict
    mesh: trimesh.Trimesh | None = None
    pieces: list[trimesh.Trimesh] | None = None
    threshold: float = DEFAULT_DECOMPOSE_THRESHOLD
    built: Part | None = None

    def part(self) -> Part:
        if self.built is not None:
            return self.built
        mesh, pieces = self.mesh, self.pieces
        assert mesh is not None and pieces is not None
        source = str(self.entry["mesh_file"])
        shapes = (np.asarray(x) for m in (mesh, *pieces) for x in (m.vertices, m.faces))
        key = content_key(f"{self.name} {self.mass!r} {self.density!r} {source}", *shapes)
        return _parts.get(  # one Part, its resting faces found once, however often the file is read
            key,
            lambda: Part.from_trimesh(
                self.name, mesh, pieces, mass=self.mass, density=self.density, source=source
            ),
        )


_parts: Memo[Part] = Memo(64)


def _read_part(r: Reader, folder: Path, before: list[Reader]) -> _PartSpec:
    r.check_keys(PART_KEYS)
    name = r.get("name", str)
    if any(b.table.get("name") == name for b in before):
        raise r.error("name", name, "a name no other part has (names must be unique)")
    mass = r.number("mass", positive=True, hi=MAX_MASS)
    density = r.number("density", DEFAULT_DENSITY, positive=True, hi=MAX_DENSITY)
    if ("mesh" in r.table) == ("builder" in r.table):
        raise r.error("mesh", r.table.get("mesh"), "exactly one of mesh = FILE or builder = NAME")
    if "builder" in r.table:
        for key in ("mesh_scale", "pieces", "decompose_threshold"):
            if key in r.table:
                raise r.error(
                    key, r.table[key], "no such key for a part made by a builder (its pieces come with it)"
                )
        builder, params = r.get("builder", str), r.get("params", dict, {})
        try:
            built = Part.from_builder(name, builder, params, mass=mass, density=density)
        except DualasmError as exc:
            raise DualasmError(f"{r.file}: {r.path('builder')}: {exc}") from None
        return _PartSpec(name, mass, density, {"builder": builder, "params": params}, built=built)
    mesh_file = (folder / r.get("mesh", str)).resolve()
    scale = r.number("mesh_scale", 1.0, positive=True)
    threshold = r.number("decompose_threshold", DEFAULT_DECOMPOSE_THRESHOLD, lo=1e-3, hi=1.0)
    spec = _PartSpec(name, mass, density, {"mesh_file": mesh_file, "mesh_scale": scale}, threshold=threshold)
    key = "mesh"
    try:
        spec.mesh = read_part_mesh(mesh_file, scale=scale, max_extent=MAX_PART_SIZE)
        if "pieces" in r.table:
            key = "pieces"
            pieces_file = (folder / r.get("pieces", str)).resolve()
            spec.pieces = read_pieces(pieces_file, scale=scale)
            spec.entry["pieces_file"] = pieces_file
        elif spec.mesh.is_convex:
            spec.pieces = [spec.mesh]
    except DualasmError as exc:
        raise DualasmError(f"{r.file}: {r.path(key)}: {exc}") from None
    return spec


def _decompose(specs: list[_PartSpec]) -> None:
    """The pieces of every mesh part that has none yet, one batch per threshold."""
    for threshold in sorted({s.threshold for s in specs if s.mesh is not None and s.pieces is None}):
        todo = [s for s in specs if s.mesh is not None and s.pieces is None and s.threshold == threshold]
        meshes = [s.mesh for s in todo if s.mesh is not None]
        for s, pieces in zip(todo, decompose_all(meshes, threshold), strict=True):
            s.pieces = pieces


def _parse_steps(top: Reader, names: list[str], threshold: float) -> list[Step]:
    rows = top.items("steps")
    steps: list[Step] = []
    for i, r in enumerate(rows, start=1):
        r.check_keys(STEP_KEYS)
        part = r.get("part", str)
        if part not in names:
            raise DualasmError(
                f"{top.file}: {r.path('part')}: unknown part {part!r}; {did_you_mean(part, names)}"
            )
        if part == names[0]:
            raise r.error("part", part, f"a part other than the base {names[0]!r} (the first listed part)")
        if any(s.part == part for s in steps):
            raise r.error("part", part, "each part added by one step only")
        # a step without its removal has it (and its insertion length, unless given) from the meshes
        given = "removal" in r.table
        inferred = () if given else tuple(k for k in ("removal", "insert_distance") if k not in r.table)
        removal = np.array([0.0, 0.0, 1.0])  # worked out from the meshes below when not given
        if given:
            removal = r.vector("removal")
            largest = float(np.abs(removal).max())
            if largest < tolerances.MIN_VECTOR_NORM:
                raise r.error("removal", removal.tolist(), "a non-zero direction (it is normalised)")
            removal = removal / largest  # then normalised without overflow, however large the entries
            removal = removal / float(np.linalg.norm(removal))
        steps.append(
            Step(
                index=i,
                part=part,
                T_asm_part=r.pose("pose"),
                removal=removal,
                insert_distance=r.number(
                    "insert_distance", DEFAULT_INSERT_DISTANCE, positive=True, hi=MAX_INSERT_DISTANCE
                ),
                threshold_deg=r.number("threshold_deg", threshold, lo=0.0, hi=180.0),
                inferred=inferred,
            )
        )
    missing = [n for n in names[1:] if not any(s.part == n for s in steps)]
    if missing:
        raise top.error("steps", f"no step adding {missing}", "one [[steps]] table per part after the base")
    return steps
