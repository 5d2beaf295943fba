"""The ``dualasm`` command: the parser made of each command group's, and the one place that
turns errors and Ctrl-C into a line and an exit status."""

from __future__ import annotations

import argparse
import logging
import logging.handlers
import os
import signal
import sys
import threading
from collections.abc import Sequence

from ..errors import DualasmError
from . import INTERRUPTED
from ._common import INTERRUPT

#: The command groups, each a module with ``add_parsers(sub, wanted)``, in the order of the help.
GROUPS = ("_tasks", "_plan", "_output", "_init", "_sim", "_bench")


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
    """Ctrl-C as one line and exit status 130, whenever it comes: while libraries load (it is
    noted, not raised, inside an import, which it would leave half done: the command then stops
    at its next progress report, :func:`stop_if_interrupted`), while they work, or after the
    work is done."""

    def __init__(self) -> None:
        INTERRUPT.clear()
        self.previous = None
        self.unraisable = sys.unraisablehook
        # Signals reach the main thread only; a background job (SIGINT ignored) stays deaf to it.
        if threading.current_thread() is threading.main_thread():
            if signal.getsignal(signal.SIGINT) is not signal.SIG_IGN:
                self.previous = signal.signal(signal.SIGINT, self._handle)

    def _handle(self, signum, frame) -> None:
        INTERRUPT.set()
        # What the interrupt breaks in a library's callbacks and finalisers is reported as
        # "Exception ignored in ...": the one line stays the only one.
        sys.unraisablehook = _ignore
        if not _importing(frame):  # a module stopped halfway stays broken (and may print as it reloads)
            raise KeyboardInterrupt

    def restore(self) -> None:
        """The handler the caller had (for a script or a test that runs :func:`main`)."""
        if self.previous is not None:
            signal.signal(signal.SIGINT, self.previous)
        sys.unraisablehook = self.unraisable


def _ignore(unraisable) -> None:
    pass


def _importing(frame) -> bool:
    """Whether ``frame`` runs inside an import: Ctrl-C there is left to the next progress report."""
    while frame is not None:
        if frame.f_code.co_filename.startswith("<frozen importlib._bootstrap"):
            return True
        frame = frame.f_back
    return False


def _leave_at_once(signum, frame) -> None:
    """Ctrl-C once the work is over (what it wrote is whole): the line, and out."""
    print(INTERRUPTED, file=sys.stderr, flush=True)  # noqa: T201
    os._exit(130)


def main(argv: Sequence[str] | None = None) -> int:
    interrupts = _Interrupts()
    held = _held_warnings()
    status = 2  # argparse's exit on a bad flag passes through
    try:
        status = _outcome(sys.argv[1:] if argv is None else list(argv))
    finally:
        _release(held, show=status in (0, 1))  # the warnings after the outcome; never before an error line
        interrupts.restore()
    return status


def _outcome(argv: list[str]) -> int:
    """The command's exit status: its own, 2 after a bad input (one line), 130 after Ctrl-C."""
    try:
        status = _run(argv)
    except KeyboardInterrupt:
        INTERRUPT.set()
        status = 130
    except DualasmError as exc:
        if not INTERRUPT.is_set():
            print(f"dualasm: error: {exc}", file=sys.stderr)  # noqa: T201
        status = 2
    except Exception:
        if not INTERRUPT.is_set():
            raise
        status = 130  # a library broken by the interrupt it swallowed while it loaded
    if INTERRUPT.is_set():  # also when a library swallowed it and the work went on
        print(INTERRUPTED, file=sys.stderr)  # noqa: T201
        status = 130
    return status


def _held_warnings() -> logging.handlers.MemoryHandler:
    """Warnings (logged, and Python's ``warnings`` from libraries) held back while the command
    runs: shown after what it printed, and not at all when it ends in an error or an interrupt,
    whose one line stays the only one (``-v`` shows everything as it comes)."""
    out = logging.StreamHandler(sys.stderr)
    out.setFormatter(logging.Formatter("%(levelname)s %(name)s: %(message)s"))
    held = logging.handlers.MemoryHandler(capacity=10_000, flushLevel=logging.CRITICAL + 1, target=out)
    held.flushOnClose = False
    root = logging.getLogger()
    root.addHandler(held)
    root.setLevel(logging.WARNING)
    logging.captureWarnings(True)
    return held


def _release(held: logging.handlers.MemoryHandler, *, show: bool) -> None:
    if not show:
        held.buffer.clear()
    held.flush()
    logging.getLogger().removeHandler(held)
    logging.captureWarnings(False)


def entry() -> None:
    """The ``dualasm`` command: :func:`main`, then out at once, with its output flushed. The
    interpreter's teardown is skipped: a Ctrl-C there would end the process without a word (and
    the teardown of the libraries loaded takes time)."""
    status = main()
    signal.signal(signal.SIGINT, _leave_at_once)
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(status)


def _run(argv: list[str]) -> int:
    parser = build_parser([a for a in argv if not a.startswith("-")])
    args = parser.parse_args(argv)
    if args.verbose:  # everything as it comes, down to INFO (-v) or DEBUG (-vv)
        root = logging.getLogger()
        root.setLevel([logging.INFO, logging.DEBUG][min(args.verbose, 2) - 1])
        for handler in root.handlers:
            if isinstance(handler, logging.handlers.MemoryHandler):
                handler.flushLevel = logging.DEBUG
    return args.func(args)
