"""From step choices to motion: the regrasps first, then for each step the holding arm fetches
the base (step 1) or moves the sub-assembly under the gravity constraint (later steps), and the
other arm fetches the next part, inserts it, releases it and goes home, or, where the holding
hand carries the sub-assembly on to the next step, straight to the next part; after a step
chosen with a put-down the holding hand sets the sub-assembly down where it took the base from.
One arm moves at a time."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from ..geometry import Array, invert
from ..geometry.tolerances import OPEN_MARGIN
from ..grasps import GraspSet
from ..gravity import HeldGravity
from ..plan import Kind
from ..robot import solve_ik
from ..task import Seated, gravity_rows
from ._config import SelectConfig
from ._context import other_arm
from ._motions import Move, Mover, chain
from ._regrasp import Hop
from ._select import Chosen, StepChoice
from ._state import Motion, WorldState


def backed_off(T_tcp: Array, select: SelectConfig) -> Array:
    """The stand-off after letting go: back along the approach and up."""
    T = T_tcp.copy()
    T[:3, 3] -= T[:3, 0] * select.standoff
    T[2, 3] += select.standoff_rise
    return T


def lifted(T_tcp: Array, height: float) -> Array:
    T = T_tcp.copy()
    T[2, 3] += height
    return T


def fetch(
    m: Mover,
    arm: str,
    name: str,
    T_part_tcp: Array,
    width: float,
    q_standoff: Array,
    step: int,
    seated: tuple[str, ...] = (),
) -> list[Move]:
    """Transit to the stand-off, approach (jaws ``OPEN_MARGIN`` off the part's ``width`` [m] on
    each side), grasp (the jaws close between this segment and the next), lift (with the parts
    ``seated`` on it, a sub-assembly the table held)."""
    robot, lift = m.robot, m.config.lift
    loads = (name, *seated)
    cols = robot.arm_columns[arm]

    def picked(s: WorldState) -> WorldState:
        for n in loads:
            s = s.picked(robot, arm, n)
        return s.opened(arm, width)

    return [
        lambda s: s.opened(arm, width + 2 * OPEN_MARGIN),
        lambda s: (
            s
            if np.array_equal(s.q[cols], q_standoff[cols])
            else m.transit(s, arm, q_standoff, step, Kind.TRANSIT)
        ),
        lambda s: m.line(s, arm, s.on_table[name] @ T_part_tcp, step, Kind.APPROACH),
        lambda s: m.still(s, arm, step, Kind.GRASP),
        picked,
        lambda s: m.line(s, arm, lifted(s.tcp(robot, arm), lift), step, Kind.LIFT, skip_loads=loads),
    ]


def regrasp_moves(m: Mover, hop: Hop, grasps: GraspSet, select: SelectConfig) -> list[Move]:
    """Pick the part (transit, approach, grasp, lift), carry it above its new pose, set it down
    (``regrasp``), release and back off along the approach (steps numbered 0)."""
    robot, arm, part = m.robot, hop.arm, hop.part
    width = float(grasps.width[hop.grasp])
    return [
        *fetch(m, arm, part, grasps.T_part_tcp[hop.grasp], width, hop.q_pre_pick, 0),
        lambda s: m.transit(s, arm, hop.q_above, 0, Kind.TRANSFER),
        lambda s: m.line(
            s, arm, lifted(s.tcp(robot, arm), -m.config.lift), 0, Kind.REGRASP, skip_loads=(part,)
        ),
        lambda s: m.still(s, arm, 0, Kind.RELEASE),
        lambda s: s.set_down(robot, arm, part).opened(arm, width + 2 * OPEN_MARGIN),
        lambda s: m.line(s, arm, backed_off(s.tcp(robot, arm), select), 0, Kind.RETREAT),
    ]


def held_gravity(m: Mover, s: WorldState, holder: str, loose: Sequence[Seated]) -> HeldGravity:
    """The gravity constraint on the sub-assembly the ``holder`` carries from state ``s``: every
    free direction of the ``loose`` parts on it beyond its threshold."""
    removals, thresholds = gravity_rows(loose)
    return HeldGravity(
        m.robot,
        holder,
        s.attached[holder][m.task.base.name],
        removals,
        thresholds,
        q_base=s.q,
        parts=[p.part for p in loose for _ in p.directions],
    )


def step_moves(
    m: Mover,
    c: StepChoice,
    holder: str,
    grasps: dict[str, GraspSet],
    gravity: bool,
    first: bool,
    *,
    away: bool = False,
    home: bool = True,
) -> list[Move]:
    """The motions of one solved step (see the module's docstring); at the ``first`` step a hand
    holds, it takes the base (with what the table held on it) from the table first. ``away``:
    the other arm is still where it backed off the part before (the step before did not send it
    home): it goes straight to its stand-off over this step's part, and the sub-assembly is
    carried with it there, or (where either cannot be planned) home first, as the choice
    assumed. Without ``home`` the other arm stays where it backs off this step's part."""
    assert c.chosen is not None
    ch: Chosen = c.chosen
    task, robot = m.task, m.robot
    base, step = task.base.name, task.steps[c.step - 1]
    adder = other_arm(holder)
    moves: list[Move] = []
    if first:
        g = grasps[base]
        assert ch.q_pre_hold is not None
        on_it = tuple(s.part for s in task.steps[: c.step - 1])
        width = float(g.width[ch.hold_grasp])
        moves += fetch(m, holder, base, g.T_part_tcp[ch.hold_grasp], width, ch.q_pre_hold, c.step, on_it)
    if first and c.step == 1:
        moves.append(lambda s: m.transit(s, holder, ch.q_assembly, 1, Kind.TRANSFER))
    else:
        loose = task.seated(c.step - 1)

        def transfer(s: WorldState) -> Motion:
            held = held_gravity(m, s, holder, loose) if gravity else None
            return m.transit(s, holder, ch.q_assembly, c.step, Kind.TRANSFER, gravity=held)

        if away:
            moves.append(_via_stand_off(m, adder, ch.q_pre_add, c.step, transfer))
        else:
            moves.append(transfer)

    def seated(s: WorldState) -> Array:
        """The part seated on the sub-assembly as it is held."""
        return s.tcp(robot, holder) @ s.attached[holder][base] @ task.T_asm_part(step.part)

    let_go = lambda s: s.handed_over(robot, adder, holder, step.part)  # noqa: E731 (onto what the holder holds)
    return [*moves, *insertion_moves(m, c, adder, grasps, seated, let_go, home=home)]


def _via_stand_off(m: Mover, arm: str, q_stand_off: Array, step: int, carry: Move) -> Move:
    """``arm`` from where it backed off straight to its stand-off over step ``step``'s part, then
    the ``carry`` of the sub-assembly; where either cannot be planned, ``arm`` home first and the
    carry from there."""

    def move(s: WorldState) -> Motion | WorldState:
        direct = chain(s, [lambda s: m.transit(s, arm, q_stand_off, step, Kind.TRANSIT), carry])
        if direct.solved:
            return direct
        return chain(s, [lambda s: m.transit(s, arm, m.robot.home, step - 1, Kind.TRANSIT), carry])

    return move


def table_step_moves(m: Mover, c: StepChoice, grasps: dict[str, GraspSet]) -> list[Move]:
    """The motions of a step the table holds: the inserting arm fetches the part, carries it
    over its seat on the resting sub-assembly, inserts it (to where the base rests, which a
    regrasp may have left a fraction of a millimetre from where it was planned), lets it go there
    and goes home."""
    task, robot = m.task, m.robot
    step, adder = task.steps[c.step - 1], other_arm(c.holding_arm)
    T_base_part = invert(task.T_asm_part(task.base.name)) @ task.T_asm_part(step.part)
    seat = lambda s: s.on_table[task.base.name] @ T_base_part  # noqa: E731 (where the base really rests)
    let_go = lambda s: s.set_down(robot, adder, step.part)  # noqa: E731 (onto the resting sub-assembly)
    idle, cols = c.holding_arm, robot.arm_columns[c.holding_arm]

    def home(s: WorldState) -> Motion | WorldState:
        """The other arm home first (where a regrasp left it elsewhere): the choice assumed it there."""
        if np.allclose(s.q[cols], robot.home[cols]):
            return s
        return m.transit(s, idle, robot.home, c.step, Kind.TRANSIT)

    return [home, *insertion_moves(m, c, adder, grasps, seat, let_go)]


def insertion_moves(
    m: Mover,
    c: StepChoice,
    adder: str,
    grasps: dict[str, GraspSet],
    seated: Callable[[WorldState], Array],
    let_go: Callable[[WorldState], WorldState],
    *,
    home: bool = True,
) -> list[Move]:
    """The ``adder`` fetches step ``c``'s part, carries it to the pre-insertion, inserts it to
    where ``seated(state)`` puts the part (world pose), releases it (``let_go``: where it goes
    then), backs off along the removal direction and goes ``home`` (or stays there)."""
    assert c.chosen is not None
    ch: Chosen = c.chosen
    robot, step = m.robot, m.task.steps[c.step - 1]
    g = grasps[step.part]
    width = float(g.width[ch.add_grasp])

    def retreat(s: WorldState) -> Array:
        T = s.tcp(robot, adder)
        T[:3, 3] += ch.T_world_asm[:3, :3] @ step.removal * step.insert_distance
        return T

    in_hand = lambda s: seated(s) @ invert(s.attached[adder][step.part])  # noqa: E731 (the hand there)
    return [
        *fetch(m, adder, step.part, g.T_part_tcp[ch.add_grasp], width, ch.q_pre_add, c.step),
        lambda s: m.transit(s, adder, ch.q_assembly, c.step, Kind.TRANSFER),
        lambda s: m.line(s, adder, in_hand(s), c.step, Kind.INSERT, skip_loads=(step.part,), precise=True),
        lambda s: m.still(s, adder, c.step, Kind.RELEASE),
        lambda s: let_go(s).opened(adder, width + 2 * OPEN_MARGIN),
        lambda s: m.line(s, adder, retreat(s), c.step, Kind.RETREAT, skip_loads=(step.part,)),
        *([lambda s: m.transit(s, adder, robot.home, c.step, Kind.TRANSIT)] if home else []),
    ]


def put_down_moves(
    m: Mover,
    c: StepChoice,
    q_pick: Array,
    width: float,
    taker: str,
    select: SelectConfig,
    *,
    gravity: bool = True,
) -> list[Move]:
    """After step ``c``, the holding hand carries the sub-assembly (under the gravity constraint)
    over where it took the base from (``q_pick``: the arm as it took it, jaws ``width`` [m]
    apart), sets it down there, lets go and backs off; then it goes home, unless it is the
    ``taker``, the arm that takes it up again."""
    task, robot = m.task, m.robot
    base, holder = task.base.name, c.holding_arm
    loose = task.seated(c.step)
    T_pick = robot.tcp(q_pick, holder)[0]
    held_parts = (base, *(s.part for s in task.steps[: c.step]))

    def carry(s: WorldState) -> Motion:
        found = solve_ik(
            robot, holder, lifted(T_pick, m.config.lift)[None], rng=m.rng.spawn(1)[0], seed=q_pick[None]
        )
        if not found.success[0]:
            reason = f"step {c.step}: {holder} arm {Kind.TRANSFER}: no IK over where the base was taken from"
            return Motion("failed", reason, (), s, c.step, holder, Kind.TRANSFER)
        held = held_gravity(m, s, holder, loose) if gravity else None
        return m.transit(s, holder, found.q[0], c.step, Kind.TRANSFER, gravity=held)

    def let_go(s: WorldState) -> WorldState:
        for name in list(s.attached[holder]):
            s = s.set_down(robot, holder, name)
        return s.opened(holder, width + 2 * OPEN_MARGIN)

    moves: list[Move] = [
        carry,
        lambda s: m.line(s, holder, T_pick, c.step, Kind.REGRASP, skip_loads=held_parts, precise=True),
        lambda s: m.still(s, holder, c.step, Kind.RELEASE),
        let_go,
        lambda s: m.line(s, holder, backed_off(s.tcp(robot, holder), select), c.step, Kind.RETREAT),
    ]
    if taker != holder:
        moves.append(lambda s: m.transit(s, holder, robot.home, c.step, Kind.TRANSIT))
    return moves


def build_segments(
    m: Mover,
    start: WorldState,
    choices: Sequence[StepChoice],
    grasps: dict[str, GraspSet],
    select: SelectConfig,
    *,
    gravity: bool = True,
    hops: Sequence[Hop] = (),
) -> Motion:
    """The segments of the regrasps ``hops`` and then of the solved step ``choices``, from the
    ``start`` state, or the first motion that could not be planned. ``grasps`` maps part names
    to the flipped-extended grasp sets. Without ``gravity`` the holding arm moves the
    sub-assembly unconstrained."""
    moves: list[Move] = [move for hop in hops for move in regrasp_moves(m, hop, grasps[hop.part], select)]
    held = [not c.on_table for c in choices]
    # a hand takes the base: at the first step it holds, after the table or after a put-down
    first = [h and (k == 0 or not held[k - 1] or choices[k - 1].put_down) for k, h in enumerate(held)]
    # between two steps the holding hand carries through, the other arm need not pass home
    stays = [k + 1 < len(choices) and held[k + 1] and not first[k + 1] for k in range(len(choices))]
    taken: Chosen | None = None  # the choice of the step at which the hand took the base
    for k, c in enumerate(choices):
        if c.on_table:
            moves += table_step_moves(m, c, grasps)
            continue
        taken = c.chosen if first[k] else taken
        away = k > 0 and stays[k - 1]
        moves += step_moves(m, c, c.holding_arm, grasps, gravity, first[k], away=away, home=not stays[k])
        if c.put_down and k + 1 < len(choices):
            assert taken is not None and taken.q_pick_hold is not None
            width = float(grasps[m.task.base.name].width[taken.hold_grasp])
            taker = choices[k + 1].holding_arm
            moves += put_down_moves(m, c, taken.q_pick_hold, width, taker, select, gravity=gravity)
    return chain(start, moves)
