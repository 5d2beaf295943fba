"""A plan judged in physics, and the verdict written beside its bundle."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

from ..errors import DualasmError
from ..files import write_text_atomically
from ..plan import Plan
from ..sim import Frame, ReplayConfig, VerifyReport, replay


def verify_plan(
    plan: Plan,
    config: ReplayConfig | None = None,
    *,
    frame_every_s: float | None = None,
    progress: Callable[[float], None] | None = None,
) -> tuple[VerifyReport, list[Frame]]:
    """Replay a solved ``plan`` in MuJoCo (:func:`dualasm.sim.replay`): the report on every
    placed part's seat, and the parts' poses every ``frame_every_s`` [s] when given (for a
    video). A plan without motion is an error: there is nothing to judge."""
    if plan.status != "solved" or not plan.segments:
        raise DualasmError(
            f"{plan.task.name}: the plan is {plan.status} ({plan.reason or 'no motion'}): nothing to replay"
        )
    return replay(plan, config, frame_every_s=frame_every_s, progress=progress)


def write_verdict(report: VerifyReport, folder: str | Path) -> Path:
    """``verify.json`` in the bundle ``folder`` (replacing one there); returns its path."""
    out = Path(folder) / "verify.json"
    write_text_atomically(out, json.dumps(report.to_json(), indent=1, allow_nan=False))
    return out
