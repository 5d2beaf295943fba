"""The one root of every exception dualasm raises for bad input or misuse."""

from __future__ import annotations

import difflib
from collections.abc import Iterable
from pathlib import Path


class DualasmError(Exception):
    """Bad input or misuse. The message names the file, the key, what was found and
    what is accepted."""


def input_error(
    file: str | Path | None,
    key: str,
    found: object,
    expected: str,
) -> DualasmError:
    """Build the canonical error: ``FILE: KEY: found F; expected E``."""
    where = f"{file}: " if file is not None else ""
    return DualasmError(f"{where}{key}: found {found}; expected {expected}")


def did_you_mean(name: str, valid: Iterable[str]) -> str:
    """A hint listing the closest valid name (if any) and all valid names."""
    valid = sorted(valid)
    close = difflib.get_close_matches(name, valid, n=1)
    hint = f"did you mean {close[0]!r}? " if close else ""
    return f"{hint}valid: {', '.join(valid)}"
