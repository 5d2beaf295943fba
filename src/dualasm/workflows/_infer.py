"""A task from CAD (``dualasm init``): meshes in assembled pose -> contacts and blocking graph ->
an order and removal directions -> start poses on stable placements in the arms' reach -> a task
file, whose base placement is chosen by planning it."""

from __future__ import annotations

import contextlib
import dataclasses
import os
import shutil
import tempfile
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..authoring import (
    Headroom,
    ReachMap,
    TaskHeader,
    decomposition_note,
    early_decomposition,
    part_names,
    task_text,
    write_init,
)
from ..errors import DualasmError, did_you_mean
from ..gravity import sliding_threshold_deg
from ..parts import Decomposition
from ..planner import plan_task, start_rotations
from ..precedence import (
    AssemblyOrder,
    BlockingGraph,
    Product,
    assembly_orders,
    blocking_graph,
    describe_directions,
    keep_graph,
    piece_overlaps,
    read_product,
    seating_margin,
    task_product,
    unseatable,
    with_free_cones,
)
from ..robot import Robot
from ..space import GASpace
from ..task import Seated, load_task

#: Orders listed in the task file's comments (the best one and the next).
ORDERS_LISTED = 5


@dataclass(frozen=True)
class InferOptions:
    units: str | None = None
    """The meshes' unit, ``mm``, ``cm`` or ``m`` (``None``: guessed from the size)."""
    name: str | None = None
    """The task's name (``None``: the task file's stem)."""
    description: str | None = None
    robot: str = "nextage"
    """Built-in robot or robot config file."""
    threshold_deg: float | None = None
    """Gravity threshold of every step [deg] (``None``: 90, and for a part no orientation keeps
    from leaving at 90, such as a pin in a through-hole, where friction lets it slide plus a
    margin: :func:`dualasm.gravity.sliding_threshold_deg`)."""
    directions: str = "icosphere2"
    """Candidate directions besides the axes and contact normals (``icosphere1`` to ``3``)."""
    trials: int = 4
    """Base placements tried by planning (seed 0), the most promising first (0: none)."""
    base: str | None = None
    """The part the others go onto (its name or its file's stem; ``None``: inferred)."""


@dataclass(frozen=True, eq=False)
class Inferred:
    """What :func:`infer_task` wrote and found."""

    task_file: Path
    meshes: Path
    """The folder of the task's meshes (``TASK_meshes/`` beside the file)."""
    names: tuple[str, ...]
    """The parts' names, in the product's order."""
    order: AssemblyOrder
    planned: bool | None
    """Whether a base placement planned (seed 0; ``None``: none was tried)."""
    unseatable: tuple[str, ...] = ()
    """Steps after which no orientation keeps the loose parts seated (see
    :func:`dualasm.precedence.unseatable`)."""


@dataclass(frozen=True, eq=False)
class Checked:
    """What :func:`check_product` found: what ``init`` would write, without its slow work."""

    names: tuple[str, ...]
    order: AssemblyOrder
    unseatable: tuple[str, ...]
    """As :attr:`Inferred.unseatable`: ``init`` would write the task and exit 1."""
    lowered: tuple[tuple[str, float], ...]
    """Parts whose step ``init`` would write with a lower threshold, and that threshold [deg]."""


@dataclass
class _Draft:
    """The product and what is known of it, and a way to write its task file."""

    product: Product
    graph: BlockingGraph
    orders: list[AssemblyOrder]
    robot: Robot
    out: Path
    options: InferOptions
    reach: tuple[ReachMap, ReachMap] | None
    """Where each arm reaches the table (``None``: parts laid out in rows)."""
    headroom: Headroom | None
    decompose: bool = True
    """Whether the parts' convex pieces are decomposed (else each mesh's hull stands in)."""
    doing: Callable[[str], None] = lambda _text: None
    """Hears what is being done (the decomposition's progress)."""
    early: Decomposition | None = None
    """The decomposition begun while the product was read, to wait for before writing."""
    in_reach: bool = True
    unplanned: str = ""
    """A comment on the placements tried when none planned."""
    lowered: dict[str, tuple[float, str]] = dataclasses.field(default_factory=dict)
    """Part -> the threshold its step is written with, and why (where 90 cannot keep it)."""

    @property
    def meshes(self) -> Path:
        return meshes_of(self.out)

    def loaded(self):
        """The task as written, its free cones worked out from the graph already made (the
        product's frame is the assembly frame moved, the parts in the task's order)."""
        task = load_task(self.out)
        names = part_names(self.product)
        graph = self.graph.reordered([names.index(p.name) for p in task.parts], [p.name for p in task.parts])
        keep_graph(task_product(task), graph, self.options.directions)  # planning the task finds it
        return with_free_cones(task, graph=graph)

    def write(self, rotations=None) -> None:
        o = self.options
        header = TaskHeader(
            o.name or self.out.stem,
            self.meshes.name,
            o.description,
            o.robot,
            threshold_of(o),
            cones=True,  # an inferred task never loses a free direction (a pin in a through-hole)
            threshold_note="given" if o.threshold_deg is not None else "",
            step_thresholds=tuple((part, deg, why) for part, (deg, why) in self.lowered.items()),
        )
        text = task_text(
            self.product,
            self.graph,
            self.orders[0],
            header,
            rotations=rotations,
            others=self.orders[1:],
            reach=self.reach,
            headroom=self.headroom,
        )
        if self.unplanned:
            text = dataclasses.replace(text, text=f"# {self.unplanned}\n{text.text}")
        if self.early is not None:  # its pieces are then at hand for write_init
            self.early.wait(lambda done, total: self.doing(decomposition_note(done, total)))
            self.early = None
        write_init(text, self.out, self.meshes, decompose=self.decompose, doing=self.doing)
        self.in_reach = text.in_reach


def meshes_of(task_file: Path) -> Path:
    """The folder of a task file's meshes: ``TASK_meshes/`` beside ``TASK.toml``."""
    return task_file.with_name(f"{task_file.stem}_meshes")


def threshold_of(options: InferOptions) -> float:
    """The threshold a task from CAD is written with [deg]: the user's, else 90."""
    return DEFAULT_THRESHOLD_DEG if options.threshold_deg is None else options.threshold_deg


#: The threshold of a task from CAD unless the user gives one: no free direction of a loose part
#: below horizontal (a post in a mortise, levered by its own weight, slides out once it points
#: down past what friction holds on a single face).
DEFAULT_THRESHOLD_DEG = 90.0


def _lower_where_needed(draft: _Draft, say) -> None:
    """With the default threshold, a part that no orientation keeps at it (free both ways along
    an axis; or sideways over a face it rests on), and each of two loose parts free in opposed
    directions where together no orientation keeps them (wheels sliding off an axle's two ends),
    gets the threshold where friction lets a part slide, plus a margin: friction holds them;
    the physics replay judges it. The other parts keep 90."""
    if draft.options.threshold_deg is not None:
        return
    from ..sim import PhysicsConfig

    mu = PhysicsConfig().friction
    low = sliding_threshold_deg(mu)
    held = f"friction {mu:g} holds it to {90 - np.degrees(np.arctan(mu)):.1f}, + 5 (verify judges it)"
    task = draft.loaded()
    lowered: dict[str, tuple[float, str]] = {}

    def at(seated) -> list[Seated]:
        return [Seated(s.part, s.directions, low if s.part in lowered else s.threshold_deg) for s in seated]

    for k in range(1, len(task.steps) + 1):
        for s in task.seated(k):
            if s.part not in lowered and seating_margin([s]) <= 1e-9:
                why = f"free along {describe_directions(s.directions)}: no orientation keeps it at 90"
                lowered[s.part] = (low, f"{why}; {held}")
    for k in range(1, len(task.steps) + 1):
        seated = [*task.seated(k), *task.seated(k - 1)]
        while seating_margin(at(seated)) <= 1e-9:
            pair = [p for p in _most_opposed(seated, lowered) if p not in lowered]
            if not pair:
                break  # lowering cannot help: left to unseatable() to say
            for p in pair:
                lowered[p] = (
                    low,
                    f"free opposite to another loose part of step {k}: no orientation keeps both "
                    f"at 90; {held}",
                )
    if lowered:
        for part, (deg, why) in lowered.items():
            say(f"gravity: {part}: threshold {deg:g} deg, {why}")
        draft.lowered = lowered
        draft.write()


def _most_opposed(seated: list[Seated], lowered) -> tuple[str, str]:
    """The parts of the two most opposed free directions of ``seated``, one of them at least
    not ``lowered`` yet."""
    rows = np.vstack([s.directions for s in seated])
    owners = [s.part for s in seated for _ in s.directions]
    fresh = np.array([o not in lowered for o in owners])
    cos = np.where(fresh[:, None] | fresh[None, :], rows @ rows.T, np.inf)
    i, j = np.unravel_index(np.argmin(cos), cos.shape)
    return owners[int(i)], owners[int(j)]


def infer_task(
    sources: Sequence[str | Path],
    out: Path,
    options: InferOptions | None = None,
    *,
    say: Callable[[str], None] | None = None,
    doing: Callable[[str], None] | None = None,
) -> Inferred:
    """The task of the meshes ``sources`` (a folder or files) written to ``out`` and its meshes
    to ``OUT_meshes/``. ``say(line)`` hears what is worth keeping, ``doing(text)`` what is being
    done."""
    options = options or InferOptions()
    say, doing = say or (lambda _t: None), doing or (lambda _t: None)
    with _staged(out) as stage, contextlib.ExitStack() as workers:  # nothing left behind on refusal
        draft = _draft(sources, stage / out.name, options, say, doing, workers=workers)
        draft.write()  # each part on its most upright placement, to rank the placements from
        unseated = _gravity(draft, say)
        planned = None if unseated else _choose_base_placement(draft, say, doing)
        if not draft.in_reach:
            say("start poses: the parts do not all fit where the arms reach from above; laid out in rows")
        _note_overlaps(draft, say)
        _move_into_place(draft, out)
    names = tuple(part_names(draft.product))
    return Inferred(out, meshes_of(out), names, draft.orders[0], planned, unseated)


def check_product(
    sources: Sequence[str | Path],
    options: InferOptions | None = None,
    *,
    say: Callable[[str], None] | None = None,
    doing: Callable[[str], None] | None = None,
) -> Checked:
    """What :func:`infer_task` would refuse (it raises the same error) or flag, in seconds: every
    check that needs only the meshes (units, mending, interference, the blocking graph, an order,
    a stable base, gravity), without the convex decomposition, the reach of the arms or any
    planning. Writes nothing."""
    options = options or InferOptions()
    say, doing = say or (lambda _t: None), doing or (lambda _t: None)
    with tempfile.TemporaryDirectory(prefix="dualasm-check-") as folder:
        staged = Path(folder) / "task.toml"
        with _named(staged, "the task init would write"):
            draft = _draft(sources, staged, options, say, doing)
            draft.write()  # and loaded: every check the task loader makes
            unseated = _gravity(draft, say)
    names = tuple(part_names(draft.product))
    lowered = tuple((part, deg) for part, (deg, _why) in draft.lowered.items())
    return Checked(names, draft.orders[0], unseated, lowered)


def _gravity(draft: _Draft, say) -> tuple[str, ...]:
    """Lower the thresholds where they must be (see :func:`_lower_where_needed`); the steps that
    gravity cannot keep seated even so, each said."""
    _lower_where_needed(draft, say)
    unseated = tuple(unseatable(draft.loaded()))
    for line in unseated:
        say(f"gravity: {line}")
    return unseated


@contextlib.contextmanager
def _staged(out: Path) -> Iterator[Path]:
    """A new folder beside ``out`` to write the task and its meshes in, removed at the end."""
    stage = Path(tempfile.mkdtemp(prefix=f".{out.stem}.init-", dir=out.parent))
    try:
        with _named(stage / out.name, f"{out} (not written)"):
            yield stage
    finally:
        shutil.rmtree(stage, ignore_errors=True)


@contextlib.contextmanager
def _named(staged: Path, name: str) -> Iterator[None]:
    """A refusal of the staged task file named as the file the user knows, ``name``."""
    try:
        yield
    except DualasmError as exc:
        if str(staged) not in str(exc):
            raise
        raise DualasmError(str(exc).replace(str(staged), name)) from exc


def _move_into_place(draft: _Draft, out: Path) -> None:
    """The staged task file and meshes folder moved to ``out`` and beside it (replacing what is
    there: the command asked for ``--force`` then)."""
    meshes = meshes_of(out)
    if meshes.is_dir():
        shutil.rmtree(meshes)
    draft.meshes.rename(meshes)
    os.replace(draft.out, out)


def _draft(
    sources, out: Path, options: InferOptions, say, doing, *, workers: contextlib.ExitStack | None = None
) -> _Draft:
    """The product read and its order found. With ``workers`` (a task to plan), the convex
    decomposition begun as soon as the product is read (its workers stop when ``workers``
    closes) and the arms' reach measured meanwhile; without, neither."""
    product = read_product(sources, options.units)
    base = None if options.base is None else base_index(product, options.base)  # before slow work
    early = None
    if workers is not None:
        early = workers.enter_context(early_decomposition(product, meshes_of(out)))
    robot = Robot.load(options.robot)
    for note in product.notes:
        say(note)
    doing(f"blocking graph of {len(product)} parts")
    # its sweeps in processes of their own, unless the decomposition's workers have the cores
    graph = blocking_graph(product, sphere=options.directions, processes=None if early is None else 1)
    orders = assembly_orders(
        product, graph, base=base, threshold_deg=threshold_of(options), limit=ORDERS_LISTED, cones=True
    )
    if early is None:
        return _Draft(product, graph, orders, robot, out, options, None, None, decompose=False)
    doing("where each arm reaches the table from above (IK)")
    reach = (ReachMap.measure(robot, "left"), ReachMap.measure(robot, "right"))
    headroom = Headroom.measure(robot)
    return _Draft(product, graph, orders, robot, out, options, reach, headroom, doing=doing, early=early)


def _choose_base_placement(draft: _Draft, say, doing) -> bool | None:
    """Plan (seed 0) with the base's most promising start placements in turn; keep the first
    that plans, else the most promising (the task file then says so). Whether one planned
    (``None``: none was tried)."""
    robot, out = draft.robot, draft.out
    loaded = load_task(out)  # what was written loads and validates
    doing("start placements: grasps that work at the start and in the assembly")
    ranked = start_rotations(loaded, robot, GASpace.build(loaded, robot.arm("left").gripper))
    base = loaded.base.name
    chosen = {part: r[0][0] for part, r in ranked.items() if r}
    tried = ranked[base][: draft.options.trials]
    last = ""
    for k, (R, useful) in enumerate(tried, start=1):
        draft.write({**chosen, base: R})
        what = f"base placement {k} of {len(tried)} ({useful} holding grasps)"
        doing(f"{what}: planning, seed 0")
        plan = plan_task(draft.loaded(), robot, seed=0)
        say(f"{what}: {plan.status} {plan.reason}")
        if plan.solved:
            return True
        last = plan.reason
    if not tried:
        draft.write(chosen)
        return None
    draft.unplanned = f"None of {len(tried)} base placements planned (seed 0); the last: {last}"
    draft.write(chosen)
    say(f"none of {len(tried)} base placements planned; kept the most promising")
    for hint in _next_moves(draft, base, len(tried), len(ranked[base])):
        say(f"next: {hint}")
    return False


def _next_moves(draft: _Draft, base: str, tried: int, placements: int) -> list[str]:
    """What the user can change when no base placement planned: more placements, another base,
    other seeds."""
    out = []
    if placements > tried:
        out.append(f"--trials {placements} tries every one of {base}'s {placements} start placements")
    if draft.options.base is None:
        others = [n for n in part_names(draft.product) if n != base]
        out.append(f"--base PART puts the others onto another part ({', '.join(others[:4])})")
    out.append("`dualasm plan TASK --seed N` tries other seeds; `--orders K` other orders onto the same base")
    return out


def _note_overlaps(draft: _Draft, say) -> None:
    names = part_names(draft.product)
    touching = [(names[i], names[j]) for i, j in np.argwhere(np.triu(draft.graph.contacts))]
    worst = piece_overlaps(load_task(draft.out), touching)
    if worst:
        o = worst[0]
        say(
            f"convex pieces: the deepest overlap with a mate at the assembled pose is {o.part}'s, "
            f"{o.depth * 1e3:.2f} mm into {o.mate} (physics fits the pieces to their mates; a smaller "
            "decompose_threshold for that part in the task brings them closer for the planner too)"
        )


def base_index(product: Product, base: str) -> int:
    """The part ``base`` names: its part name (``part3``) or its file's stem (``3``)."""
    names = part_names(product)
    for candidates in (names, list(product.names)):
        if base in candidates:
            return candidates.index(base)
    raise DualasmError(f"--base {base}: no such part; {did_you_mean(base, names)}")
