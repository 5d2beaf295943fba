"""The ``dualasm`` command: the parser made of each command group's, and the one place that
turns errors and Ctrl-C into a line and an exit status."""

from __future__ import annotations

import argparse
import logging
import os
import signal
import sys
from collections.abc import Sequence

from ..errors import DualasmError

#: The command groups, each a module with ``add_parsers(sub, wanted)``, in the order of the help.
GROUPS = ("_tasks", "_plan", "_output", "_init", "_sim", "_bench")

INTERRUPTED = "dualasm: interrupted (nothing half-written is left behind)"


def build_parser(words: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """The command line. ``words``: the arguments that are not options; the planner's and the
    grasps' generated flags (which import the planner) are added only to a command named among
    them, so ``dualasm --help`` and the light commands start without it (``None``: to all)."""
    import importlib

    def wanted(command: str) -> bool:
        return words is None or command in words

    parser = argparse.ArgumentParser(
        prog="dualasm",
        description="Dual-arm robotic assembly planning that respects gravity. "
        "Units: metres, radians (degrees only where an option says _deg), kilograms, seconds.",
    )
    parser.add_argument("-v", "--verbose", action="count", default=0, help="more log output (-vv for debug)")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for group in GROUPS:
        importlib.import_module(f"{__package__}.{group}").add_parsers(sub, wanted)
    return parser


class _Interrupts:
    """Ctrl-C as one line and exit status 130, whenever it comes: while libraries load, while a
    library that swallows ``KeyboardInterrupt`` works, or after the work is done."""

    def __init__(self) -> None:
        self.seen = False
        self.done = False
        signal.signal(signal.SIGINT, self._handle)

    def _handle(self, signum, frame) -> None:
        self.seen = True
        if self.done:  # the work is over (what it wrote is whole): leave now, nothing to unwind
            print(INTERRUPTED, file=sys.stderr, flush=True)  # noqa: T201
            os._exit(130)
        raise KeyboardInterrupt


def main(argv: Sequence[str] | None = None) -> int:
    interrupts = _Interrupts()
    try:
        status = _run(sys.argv[1:] if argv is None else list(argv))
    except KeyboardInterrupt:
        interrupts.seen = True
        status = 130
    except DualasmError as exc:
        print(f"dualasm: error: {exc}", file=sys.stderr)  # noqa: T201
        status = 2
    if interrupts.seen:  # also when a library swallowed it and the work went on
        print(INTERRUPTED, file=sys.stderr)  # noqa: T201
        status = 130
    interrupts.done = True
    return status


def _run(argv: list[str]) -> int:
    parser = build_parser([a for a in argv if not a.startswith("-")])
    args = parser.parse_args(argv)
    level = [logging.WARNING, logging.INFO, logging.DEBUG][min(args.verbose, 2)]
    logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s")
    return args.func(args)
