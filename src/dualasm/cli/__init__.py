"""The ``dualasm`` command (a leaf): one small module per command group, each parsing its flags,
calling a workflow and printing what came of it.

Nothing is imported here until it is called, so that a Ctrl-C while the command starts is
caught (:func:`entry`) like one at any later moment."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import argparse
    from collections.abc import Sequence

#: What Ctrl-C prints, whenever it comes.
INTERRUPTED = "dualasm: interrupted (nothing half-written is left behind)"


def entry() -> None:
    """The ``dualasm`` command: see :func:`dualasm.cli._main.entry`."""
    import os
    import sys

    try:
        from ._main import entry as run
    except KeyboardInterrupt:  # while the command line itself loads
        print(INTERRUPTED, file=sys.stderr, flush=True)  # noqa: T201
        os._exit(130)
    run()


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line on ``argv`` (default: ``sys.argv[1:]``); returns the exit status."""
    from ._main import main as run

    return run(argv)


def build_parser(words: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """The command line (see :func:`dualasm.cli._main.build_parser`)."""
    from ._main import build_parser as build

    return build(words)
