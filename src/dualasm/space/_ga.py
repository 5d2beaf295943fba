"""The G-A spaces of a task: every part's grasps and stable placements, and the assembly
space, cached on disk under a hash of what they are made from (meshes, gripper, knobs)."""

from __future__ import annotations

import dataclasses
import hashlib
import json
import logging
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import trimesh

from ..cache import cache_dir, save_arrays
from ..collision import ConvexSet, Obstacle, hands_free
from ..config import ConfigError
from ..errors import DualasmError, did_you_mean
from ..geometry import Array
from ..grasps import GraspConfig, GraspSet, part_grasps
from ..placements import Placements, stable_placements
from ..robot import GripperConfig
from ..task import Task
from ._assembly import AssemblySpace, SpaceConfig

log = logging.getLogger(__name__)
CACHE_VERSION = 2  # 2: antipodal grasps on curved faces


@dataclass(frozen=True, eq=False)
class GASpace:
    task: Task
    gripper: GripperConfig
    grasps: dict[str, GraspSet] = field(repr=False)
    placements: dict[str, Placements] = field(repr=False)
    assembly: AssemblySpace = field(repr=False)
    key: str = ""
    from_cache: bool = False
    synthesis_s: dict[str, float] = field(default_factory=dict)
    """Seconds of synthesis per part (0 when read from the cache)."""

    @classmethod
    def build(
        cls,
        task: Task,
        gripper: GripperConfig,
        grasp_config: GraspConfig | None = None,
        space_config: SpaceConfig | None = None,
        *,
        use_cache: bool = True,
    ) -> GASpace:
        grasp_config = grasp_config or GraspConfig()
        space_config = space_config or SpaceConfig()
        key = cache_key(task, gripper, grasp_config)
        path = cache_dir() / f"ga-{task.name}-{key}.npz"
        assembly = AssemblySpace.for_task(task, space_config)
        if use_cache and path.is_file():
            grasps, placements = _read(path, task)
            return cls(
                task, gripper, grasps, placements, assembly, key, True, {p.name: 0.0 for p in task.parts}
            )
        grasps, placements, seconds = {}, {}, {}
        for p in task.parts:
            t = time.perf_counter()
            grasps[p.name] = part_grasps(p.part, gripper, part_grasp_config(grasp_config, task, p.name))
            placements[p.name] = stable_placements(p.part, grasps[p.name], gripper)
            seconds[p.name] = time.perf_counter() - t
        if use_cache:
            _write(path, grasps, placements)
        return cls(task, gripper, grasps, placements, assembly, key, False, seconds)

    def free_at_start(
        self, name: str, table_height: float, layout: Mapping[str, Array] | None = None
    ) -> np.ndarray:
        """``(g,) bool``: grasps of part ``name`` where it rests that clear the table and the other
        parts where they rest: at their start poses, or at the world poses ``layout`` gives."""
        T = layout[name] if layout is not None else self.task.T_world_start(name, table_height)
        return self.free_on_table(name, T, table_height, layout)

    def free_on_table(
        self, name: str, T_world_part: Array, table_height: float, layout: Mapping[str, Array] | None = None
    ) -> np.ndarray:
        """``(g,) bool``: grasps of part ``name`` resting at ``T_world_part`` that clear the table
        and the other parts at their start poses (or at the world poses ``layout`` gives)."""
        table = table_slab(table_height)
        others = [
            Obstacle.part(
                p.part,
                layout[p.name] if layout is not None else self.task.T_world_start(p.name, table_height),
            )
            for p in self.task.parts
            if p.name != name
        ]
        world = ConvexSet([piece for o in [table, *others] for piece in o.pieces])
        g = self.grasps[name]
        return hands_free(self.gripper, g.T_part_tcp, g.width, world, T_world_frame=T_world_part)[0]

    def free_in_assembly(self, name: str, present: list[str], along: Sequence[float] = (0.0,)) -> np.ndarray:
        """``(g,) bool``: grasps of part ``name`` at its assembled pose that clear the parts
        ``present`` at theirs (all in the assembly frame, so the same at every assembly pose);
        for a part that is inserted, at every point ``along`` its insertion (fractions of the
        insertion distance, 0 seated: the hand carrying it must not pass through its mates)."""
        obstacles = [
            Obstacle.part(self.task.part(o).part, self.task.T_asm_part(o)) for o in present if o != name
        ]
        g = self.grasps[name]
        if not obstacles:
            return np.ones(len(g), dtype=bool)
        pieces = ConvexSet([piece for o in obstacles for piece in o.pieces])
        step = next((s for s in self.task.steps if s.part == name), None)
        T = self.task.T_asm_part(name)[None] if step is None else step.inserting(along)
        return np.asarray(
            hands_free(self.gripper, g.T_part_tcp, g.width, pieces, T_world_frame=T).all(axis=0)
        )

    def free_of_table(self, name: str, T_world_asm: Array, table_height: float) -> np.ndarray:
        """``(n, g) bool``: grasps of part ``name`` at its assembled pose in each assembly pose
        that clear the table."""
        table = ConvexSet(table_slab(table_height).pieces)
        g = self.grasps[name]
        T = np.asarray(T_world_asm) @ self.task.T_asm_part(name)
        return hands_free(self.gripper, g.T_part_tcp, g.width, table, T_world_frame=T)


def table_slab(height: float) -> Obstacle:
    """The table as a hand sees it near a part: a wide slab whose top is z = ``height``."""
    slab = trimesh.creation.box(
        (2.0, 2.0, 0.05), trimesh.transformations.translation_matrix((0.45, 0.0, height - 0.025))
    )
    return Obstacle("table", (slab,))


def part_grasp_config(config: GraspConfig, task: Task, name: str) -> GraspConfig:
    """``config`` with the grasp settings the task gives part ``name`` (its ``grasps`` table)."""
    p = task.part(name)
    if not p.grasps:
        return config
    where = f"{task.source or task.name}: parts[{name}].grasps"
    fields = {f.name for f in dataclasses.fields(config)}
    values = {}
    for key, value in p.grasps.items():
        if key not in fields:
            raise DualasmError(f"{where}.{key}: unknown key; {did_you_mean(key, fields)}")
        if isinstance(getattr(config, key), int) and not float(value).is_integer():
            raise DualasmError(f"{where}.{key}: found {value!r}; expected an integer")
        values[key] = type(getattr(config, key))(value)
    try:
        return dataclasses.replace(config, **values)
    except ConfigError as exc:
        raise DualasmError(f"{where}.{exc.key}: found {exc.found!r}; expected {exc.expected}") from None


def cache_key(task: Task, gripper: GripperConfig, config: GraspConfig) -> str:
    h = hashlib.sha256()
    for p in task.parts:
        h.update(p.name.encode())
        h.update(json.dumps(dict(p.grasps), sort_keys=True).encode())
        h.update(np.ascontiguousarray(p.part.mesh.vertices).tobytes())
        h.update(np.ascontiguousarray(p.part.mesh.faces).tobytes())
        h.update(np.asarray(p.part.com).tobytes())
    h.update(
        json.dumps(
            [
                CACHE_VERSION,
                gripper.stroke,
                gripper.palm_size.tolist(),
                gripper.finger_size.tolist(),
                gripper.finger_tip,
                dataclasses.asdict(config),
            ]
        ).encode()
    )
    return h.hexdigest()[:16]


def _write(path: Path, grasps: dict[str, GraspSet], placements: dict[str, Placements]) -> None:
    arrays = {}
    for name, g in grasps.items():
        arrays.update(
            {
                f"{name}/T": g.T_part_tcp,
                f"{name}/width": g.width,
                f"{name}/contacts": g.contacts,
                f"{name}/facets": g.facets,
            }
        )
        pl = placements[name]
        arrays.update(
            {
                f"{name}/placement_T": pl.T_table_part,
                f"{name}/placement_margin": pl.margin,
                f"{name}/placement_grasps": pl.grasps,
            }
        )
    save_arrays(path, arrays, compressed=True)


def _read(path: Path, task: Task) -> tuple[dict[str, GraspSet], dict[str, Placements]]:
    data = np.load(path, allow_pickle=False)
    grasps, placements = {}, {}
    for p in task.parts:
        n = p.name
        grasps[n] = GraspSet(
            n, data[f"{n}/T"], data[f"{n}/width"], data[f"{n}/contacts"], data[f"{n}/facets"]
        )
        placements[n] = Placements(
            n, data[f"{n}/placement_T"], data[f"{n}/placement_margin"], data[f"{n}/placement_grasps"]
        )
    log.info("G-A spaces of %s read from %s", task.name, path)
    return grasps, placements
