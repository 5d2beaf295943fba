"""The table as the holder: when no hand can hold the sub-assembly for every step, the base stays
on the table where it rests and each part is inserted onto it there, by whichever arm reaches
(the other arm stays at home). Each loose part must stay seated on the resting sub-assembly: by
gravity (its free directions beyond their thresholds) or by the table (a free direction into
the table, for a part that stands on it); and the sub-assembly's centre of mass must stay over
what it stands on. Where no arm reaches a part and its seat with the base where it starts, a
hand first carries the base to another spot (:func:`relocated`); where the table can hold the
sub-assembly for the first steps only, a hand takes it up for the rest (:func:`take_up`)."""

from __future__ import annotations

import numpy as np

from ..collision import Attachment, ConvexSet, FastChecker, Obstacle, gripper_links, hands_free
from ..geometry import Array, invert, rot_z
from ..geometry.tolerances import CONTACT
from ..gravity import GRAVITY, table_blocks
from ..plan import StepCounts
from ..robot import ARMS, solve_ik
from ..space import table_slab
from ._config import RegraspConfig
from ._context import Setting, other_arm, pick_ups
from ._regrasp import Hop, _bounds, _hop, _overlaps, _spots
from ._select import Chosen, Exclusions, Memory, StepChoice, held_by

#: The arm named in exclusions of a grasp that the table-held steps ruled out.
TABLE = "table"

#: A part of the sub-assembly stands on the table within this of its top [m] (the support).
STANDS = 5e-4


def T_world_asm_on_table(setting: Setting) -> Array:
    """``(4, 4)``: the assembly frame with the base where it rests on the table."""
    task = setting.task
    return setting.layout[task.base.name] @ invert(task.T_asm_part(task.base.name))


def select_on_table(setting: Setting, *, rng: np.random.Generator, exclude: Exclusions) -> list[StepChoice]:
    """Choices for every step with the sub-assembly on the table where the base rests (see the
    module's docstring): an arm, its grasp of the added part and its configurations at the
    pick-up and at the insertion. Returns every step's choice, or those up to the first that
    fails, ending with its failure. Grasps ``exclude`` names under :data:`TABLE` are not tried."""
    task = setting.task
    T_world_asm = T_world_asm_on_table(setting)
    layout = dict(setting.layout)
    out: list[StepChoice] = []
    for k, step in enumerate(task.steps, start=1):
        here = setting.with_layout(layout)
        why = unsupported(here, k, T_world_asm)
        if why:
            out.append(_failed(k, why))
            return out
        banned = {g for a, kk, g in exclude.add if a == TABLE and kk == k}
        reasons = []
        for adder in ARMS:
            choice = _step_on_table(here, k, adder, T_world_asm, banned, rng)
            if choice.solved:
                break
            reasons.append(choice.reason)
        else:
            out.append(_failed(k, "; ".join(reasons)))
            return out
        out.append(choice)
        layout[step.part] = T_world_asm @ task.T_asm_part(step.part)
    return out


def relocated(
    setting: Setting,
    rng: np.random.Generator,
    config: RegraspConfig,
    lift: float,
    exclude: Exclusions,
    beat: int = 0,
) -> tuple[Hop, list[StepChoice]] | None:
    """Where the base's own spot leaves no arm a way to insert a part onto it: an arm carries
    the base, the same face down and turned by each of ``config.yaws_deg``, to another free spot
    of the table (the grid cells nearest the point between the hands at home, ``config.spots``
    of them) from which every step works on the table, else the one from which the most steps
    do (more than ``beat``, the steps that work where it is). The hop and the steps' choices
    there (ending with the first failure), or ``None``."""
    task = setting.task
    if beat >= _reachable_steps(setting):
        return None  # what stops the steps there stops them at every spot
    base = task.base.name
    part = task.part(base).part
    T_from = setting.layout[base]
    home = setting.robot.home
    middle = np.mean([setting.robot.tcp(home, arm)[0][:2, 3] for arm in ARMS], axis=0)  # both hands' front
    others = [_bounds(p.part, setting.layout[p.name]) for p in task.parts if p.name != base]
    best: tuple[Hop, list[StepChoice]] | None = None
    for spot in _spots(setting, middle, config)[1:]:
        for yaw in np.radians(config.yaws_deg):
            T_to = T_from.copy()
            T_to[:3, :3] = rot_z(yaw) @ T_from[:3, :3]
            T_to[:2, 3] = spot - (T_to[:3, :3] @ part.com)[:2]
            if _overlaps(_bounds(part, T_to), others, config.clearance):
                continue
            hop = _hop(setting, base, T_from, T_to, rng, lift)
            if hop is None:
                continue
            there = setting.with_layout({**setting.layout, base: T_to})
            choices = select_on_table(there, rng=rng, exclude=exclude)
            if choices[-1].solved:
                return hop, choices
            if len(choices) - 1 > max(beat, len(best[1]) - 1 if best else 0):
                best = hop, choices
    return best


def _reachable_steps(setting: Setting) -> int:
    """How many steps could work on the table wherever the base rests (same face down): up to
    the first whose loose parts neither gravity nor the table keeps seated, or whose part would
    go into the table (neither changes as the base moves or turns on the table)."""
    task, config = setting.task, setting.config
    T_world_asm = T_world_asm_on_table(setting)
    for k, step in enumerate(task.steps, start=1):
        low = _lowest(task.part(step.part).part.mesh.vertices, T_world_asm @ step.inserting(config.along))
        if unsupported(setting, k, T_world_asm) or low < setting.table_height - CONTACT:
            return k - 1
    return len(task.steps)


def _failed(k: int, reason: str) -> StepChoice:
    return StepChoice("failed", f"step {k} (on the table): {reason}", k, ARMS[0], on_table=True)


def unsupported(setting: Setting, k: int, T_world_asm: Array, *, table: bool = True) -> str:
    """Why the sub-assembly of the first ``k`` steps cannot rest on the table where the base
    does (empty: it can): a loose part that neither gravity nor the table (unless ``table`` is
    false: the sub-assembly is to be lifted) keeps seated, or the centre of mass beyond what
    stands on the table."""
    task, h = setting.task, setting.table_height
    for s in task.seated(k):
        T_part = T_world_asm @ task.T_asm_part(s.part)
        world = s.directions @ T_world_asm[:3, :3].T
        free = ~table_blocks(world, task.part(s.part).part.mesh.vertices, T_part, h)
        if not table:
            free[:] = True
        angles = np.degrees(np.arccos(np.clip(world[free] @ GRAVITY, -1.0, 1.0)))
        if len(angles) and angles.min() <= s.threshold_deg:
            return (
                f"{s.part} would slide off the resting sub-assembly: a free direction at "
                f"{angles.min():.0f} deg to gravity (threshold {s.threshold_deg:g})"
            )
    names = [p.name for p in task.parts][: k + 1]
    feet, mass, moment = [], 0.0, np.zeros(3)
    for n in names:
        part = task.part(n).part
        T = T_world_asm @ task.T_asm_part(n)
        v = part.mesh.vertices @ T[:3, :3].T + T[:3, 3]
        feet.append(v[v[:, 2] <= h + STANDS, :2])
        mass += part.mass
        moment += part.mass * (T[:3, :3] @ part.com + T[:3, 3])
    if not _inside(moment[:2] / mass, np.vstack(feet)):
        return "its centre of mass would be beyond what it stands on"
    return ""


def _inside(point: Array, feet: Array) -> bool:
    """Whether ``point (2,)`` is within the convex hull of ``feet (n, 2)``."""
    if len(feet) < 3:
        return False
    from scipy.spatial import ConvexHull, QhullError  # only the table-held steps need it

    try:
        hull = ConvexHull(feet)
    except QhullError:  # the feet on a line: no area to stand on
        return False
    return bool(np.all(hull.equations[:, :2] @ point + hull.equations[:, 2] <= 1e-9))


def _step_on_table(
    setting: Setting, k: int, adder: str, T_world_asm: Array, banned: set[int], rng: np.random.Generator
) -> StepChoice:
    """Step ``k`` by ``adder`` onto the resting sub-assembly (the parts before it in
    ``setting.layout``), with the first grasp (in a seeded order) that works."""
    task, robot, config = setting.task, setting.robot, setting.config
    step = task.steps[k - 1]
    part, grasps = step.part, setting.grasps[step.part]
    names = setting.names
    placed = names[: names.index(part)]
    T_seat = T_world_asm @ task.T_asm_part(part)
    T_pre = T_seat.copy()
    T_pre[:3, 3] += T_world_asm[:3, :3] @ step.removal * step.insert_distance

    def fail(why: str, counts: StepCounts | None = None) -> StepChoice:
        return StepChoice("failed", f"{adder} arm: {why}", k, other_arm(adder), counts=counts or StepCounts())

    low = _lowest(task.part(part).part.mesh.vertices, T_world_asm @ step.inserting(config.along))
    if low < setting.table_height - CONTACT:
        return fail(
            f"{part} would reach {1e3 * (setting.table_height - low):.1f} mm into the table on its way in"
        )
    ok = setting.free_at_start(part) & setting.free_in_assembly(part, [*placed, part])
    ok &= _clear_on_table(setting, part, T_world_asm @ step.inserting(config.along))
    ok[sorted(g for g in banned if g < len(ok))] = False
    counts = StepCounts(add_grasps=int(ok.sum()))
    if not ok.any():
        return fail(
            f"no grasp of {part} clear of the table and the parts at its start and on its seat", counts
        )
    picks = pick_ups(setting, adder, part, rng.permutation(np.flatnonzero(ok)), rng)
    if not len(picks.idx):
        return fail(f"no grasp of {part} it can reach where it rests", counts)
    Ts = grasps.T_part_tcp[picks.idx]
    ins = solve_ik(robot, adder, T_seat @ Ts, rng=rng, config=config.seat_ik)
    pre = solve_ik(robot, adder, T_pre @ Ts, rng=rng, seed=ins.q, config=config.screen_ik)
    no_flip = np.abs(pre.q - ins.q).max(axis=1) < config.max_insert_flip
    rows = np.flatnonzero(ins.success & pre.success & no_flip)
    if len(rows):
        rows = rows[_clear_at_seat(setting, adder, part, picks.idx[rows], pre.q[rows], ins.q[rows])]
    if not len(rows):
        return fail(f"no grasp of {part} it picks up also reaches its seat on the table, arm clear", counts)
    r = int(rows[0])
    chosen = Chosen(
        pose=-1,
        T_world_asm=T_world_asm,
        hold_grasp=-1,
        add_grasp=int(picks.idx[r]),
        q_assembly=pre.q[r],
        q_insert=ins.q[r],
        q_pick_add=picks.q_pick[r],
        q_pre_add=picks.q_pre[r],
    )
    return StepChoice("solved", "", k, other_arm(adder), chosen, counts, on_table=True)


def _lowest(vertices: Array, T_world_part: Array) -> float:
    """The lowest world z of ``vertices (n, 3)`` at any of the poses ``T_world_part (m, 4, 4)``."""
    return float((vertices @ T_world_part[:, 2, :3].T + T_world_part[:, 2, 3]).min())


def _clear_on_table(setting: Setting, part: str, T_world_part: Array) -> np.ndarray:
    """``(g,) bool`` of the flipped-extended grasps of ``part``: the hand clear of the table and
    of every other part where it rests, at each of the part's poses ``T_world_part (m, 4, 4)``."""
    grasps = setting.grasps[part]
    others = [Obstacle.part(p.part, setting.layout[p.name]) for p in setting.task.parts if p.name != part]
    world = ConvexSet([piece for o in [table_slab(setting.table_height), *others] for piece in o.pieces])
    gripper = setting.robot.arm(ARMS[0]).gripper
    free = hands_free(gripper, grasps.T_part_tcp, grasps.width, world, T_world_frame=T_world_part)
    return np.asarray(free.all(axis=0))


def _clear_at_seat(
    setting: Setting, adder: str, part: str, idx: np.ndarray, q_pre: Array, q_ins: Array
) -> np.ndarray:
    """``(m,) bool``: the arm (the other at home) clear at the pre-insertion carrying the part by
    grasps ``idx``, and at the insertion (its gripper left out: the grasps' own check) with the
    insertion's margin, of the table and every part where it rests."""
    s = setting
    scene: list[Obstacle] = [s.table, *s.resting(but=(part,))]
    load = Attachment(adder, s.task.part(part).part, np.eye(4))
    width = s.grasps[part].width[idx]
    carrying = FastChecker(s.robot, s.model, scene, [load])
    T_load = invert(s.grasps[part].T_part_tcp[idx])[:, None]
    ok = carrying.valid(q_pre, T_load, {adder: width})
    if ok.any():
        seated = FastChecker(
            s.robot,
            s.model,
            scene,
            margin=s.config.insert_margin,
            skip_links=sorted(gripper_links(s.robot, adder)),
        )
        ok[ok] = seated.valid(q_ins[ok], None, {adder: width[ok]})
    return ok


def take_up(
    setting: Setting,
    table: list[StepChoice],
    *,
    rng: np.random.Generator,
    arms: tuple[str, ...],
    exclude: Exclusions,
    deadline: float,
    spent,
    memory: Memory,
) -> list[StepChoice] | None:
    """The table holds the sub-assembly for the steps ``table`` solved (it ends with the first
    it could not), then a hand takes it up for the rest: the choices of every step, or ``None``
    (nothing on the table yet, a loose part that gravity alone would not keep seated once
    lifted, or no hand that holds it to the end)."""
    done = [c for c in table if c.solved]
    if not done or len(done) == len(table):
        return None
    task, k = setting.task, len(done) + 1
    T_world_asm = T_world_asm_on_table(setting)
    if unsupported(setting, k - 1, T_world_asm, table=False):
        return None
    seats = {s.part: T_world_asm @ task.T_asm_part(s.part) for s in task.steps[: k - 1]}
    layout = {**setting.layout, **seats}
    held = setting.taken_up_at(k, layout)
    for arm in arms:
        chosen = held_by(held, arm, rng=rng, exclude=exclude, deadline=deadline, spent=spent, memory=memory)
        if chosen[-1].solved:
            return [*done, *chosen]
    return None
