"""What several commands share: where an output may go, the planner's and the physics' flags,
seed lists, and a console for messages."""

from __future__ import annotations

import argparse
import threading
from pathlib import Path
from typing import Any

from ..errors import DualasmError
from ._flags import add_config_flags, config_from_args, given_fields

#: Set by Ctrl-C (the command line's handler).
INTERRUPT = threading.Event()


def stop_if_interrupted() -> None:
    """Raise ``KeyboardInterrupt`` when Ctrl-C came and was swallowed (some libraries catch
    every exception as they import): long commands call this where they report progress and
    before they write what they made."""
    if INTERRUPT.is_set():
        raise KeyboardInterrupt


def check_out_file(path: str, suffixes: tuple[str, ...] = (), *, new: bool = False) -> Path:
    """Where an ``--out`` file (or bag folder) may go: a name ending in one of ``suffixes`` (when
    given), in an existing folder, not a folder itself, and not there yet when ``new``."""
    out = Path(path)
    if suffixes and out.suffix not in suffixes:
        raise DualasmError(f"--out {path}: expected a {' or '.join(suffixes)} file name")
    if not out.parent.is_dir():
        raise DualasmError(f"--out {path}: the folder {out.parent} does not exist; expected an existing one")
    if new and out.exists():
        raise DualasmError(f"--out {path}: exists already; expected a new path (nothing is overwritten)")
    if out.is_dir():
        raise DualasmError(f"--out {path}: is a folder; expected a file name")
    return out


def messages() -> Any:
    """A console for progress and messages (standard error; lines are not broken mid-path)."""
    from rich.console import Console

    return Console(stderr=True, soft_wrap=True)


def add_plan_flags(p: argparse.ArgumentParser) -> None:
    """Every knob of the planner (generated from :class:`dualasm.planner.PlanConfig`), and the
    task override ``--threshold-deg``."""
    from ..planner import PlanConfig

    p.add_argument(
        "--threshold-deg",
        type=float,
        default=None,
        help="gravity threshold of every step [deg] (default: the task's)",
    )
    add_config_flags(p, PlanConfig, "planner")


def plan_config(args: argparse.Namespace, task=None):
    """The planner's settings: its defaults, under the assembly-space settings ``task`` needs
    (its ``[space]``), under the flags of :func:`add_plan_flags` the user gave."""
    from ..planner import PlanConfig

    config = config_from_args(args, PlanConfig)
    if task is None:
        return config
    chosen = [path[-1] for path in given_fields(args, PlanConfig) if path[0] == "space"]
    return config.for_task(task, chosen)


def open_task(args: argparse.Namespace, name: str | None = None):
    """The task ``name`` (default: ``args.task``), with ``--threshold-deg`` where given."""
    from ..workflows import open_task

    threshold = getattr(args, "threshold_deg", None)
    if threshold is not None and not 0.0 <= threshold <= 180.0:
        raise DualasmError(f"--threshold-deg {threshold}: expected degrees in [0, 180]")
    return open_task(args.task if name is None else name, threshold_deg=threshold)


def add_replay_flags(p: argparse.ArgumentParser) -> None:
    """The physics of a replay (friction, tolerances, step, settling, overlap allowed)."""
    from ..sim import ReplayConfig

    add_config_flags(p, ReplayConfig, "physics (MuJoCo)")


def replay_config(args: argparse.Namespace):
    from ..sim import ReplayConfig

    return config_from_args(args, ReplayConfig)


def seeds(text: str) -> list[int]:
    """``0-9`` or ``0,3,5`` as a list of seeds."""
    try:
        if "-" in text:
            lo, hi = (int(v) for v in text.split("-"))
            return list(range(lo, hi + 1))
        return [int(v) for v in text.split(",")]
    except ValueError:
        raise DualasmError(f"--seeds {text!r}: expected a range like 0-9 or a list like 0,3,5") from None
