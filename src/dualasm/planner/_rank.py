"""The order in which holding grasps are tried: the holding hand keeps its grasp for every step,
so the grasps that leave the other hand a way to every later part come first."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..robot import solve_ik
from ._context import Setting, other_arm, pick_ups


class Ranking(NamedTuple):
    order: np.ndarray
    """Rows of the ranked grasps, best first."""
    score: np.ndarray
    """Each grasp's room score (the first key); negative: some later part has no way in."""
    blocked: str | None
    """The first later part the other arm cannot take for the assembly at all (then nothing is
    ranked)."""
    room_for: dict[str, int] = {}  # noqa: RUF012  (a NamedTuple's default, never mutated)
    """Later part -> how many of the holding grasps leave the other hand a way to insert it."""

    def in_the_way(self, base: str, held: int) -> str:
        """Why no holding grasp of ``base`` (of ``held``) serves every later part: the parts
        every grasp is in the way of, else how many grasps serve each."""
        none = [p for p, n in self.room_for.items() if n == 0]
        if none:
            return (
                f"every holding grasp of {base} is in the way of {', '.join(none)}: the holding hand "
                "crosses the path of each grasp the other hand can take it with for the assembly"
            )
        each = ", ".join(f"{p} {n}" for p, n in self.room_for.items())
        return (
            f"no holding grasp of {base} leaves the other hand a way to every later part (of {held} "
            f"holding grasps, those that leave a way: {each})"
        )


def rank_holds(setting: Setting, arm: str, idx: np.ndarray, rng: np.random.Generator) -> Ranking:
    """Rank the holding grasps ``idx`` of ``arm``: first by the room they leave the other hand
    for every later part (its grasps it can take from the table that clear the holding hand in
    the assembly; the larger their share, in tenths, the better; a step with none rules the
    grasp out), then by the later steps the arm reaches (IK at a seeded sample of each step's
    allowed poses), then by the poses it reaches; a stable sort keeps the seeded order among
    equals."""
    s = setting
    names = s.names
    grasps = s.grasps[s.task.base.name]
    unranked = Ranking(np.arange(len(idx)), np.zeros(len(idx), dtype=np.int64), None)
    room = np.zeros(len(idx), dtype=np.int64)
    room_for: dict[str, int] = {}
    reach = []
    for k in range(s.first_held + 1, s.held_steps + 1):
        part = s.task.steps[k - 1].part
        add = s.free_in_assembly(part, names[: names.index(part) + 1]) & s.free_at_start(part)
        takeable = pick_ups(s, other_arm(arm), part, np.flatnonzero(add), rng).idx
        if not len(takeable):
            return unranked._replace(blocked=part)
        add = np.isin(np.arange(len(add)), takeable)
        clear = np.array([(s.clear_of_hold(arm, part, g) & add).sum() for g in idx], dtype=np.int64)
        room += np.where(clear > 0, 1 + (10 * clear) // max(1, int(add.sum())), -100)
        room_for[part] = int((clear > 0).sum())
        poses = s.allowed_poses(k, limit=False)
        if not len(poses):  # the step fails anyway, with its own reason
            return unranked
        poses = rng.choice(poses, min(s.config.rank_poses, len(poses)), replace=False)
        T = s.ga.assembly.T_world_asm[poses][:, None] @ grasps.T_part_tcp[idx][None]
        ok = solve_ik(s.robot, arm, T.reshape(-1, 4, 4), rng=rng, config=s.config.screen_ik).success
        reach.append(ok.reshape(len(poses), len(idx)).sum(axis=0))
    reach = np.array(reach).reshape(len(reach), len(idx))  # no row where the hand holds for one step
    steps, poses = (reach > 0).sum(axis=0), reach.sum(axis=0)
    return Ranking(np.lexsort((-poses, -steps, -room)), room, None, room_for)
