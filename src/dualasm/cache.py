"""Where dualasm keeps what it computes once and reuses (sphere models, G-A spaces)."""

from __future__ import annotations

import os
from pathlib import Path


def cache_dir() -> Path:
    """``$DUALASM_CACHE`` or ``~/.cache/dualasm``."""
    return Path(os.environ.get("DUALASM_CACHE", Path.home() / ".cache" / "dualasm"))
