"""Where dualasm keeps what it computes once and reuses (sphere models, G-A spaces, convex
pieces of meshes), and how it writes there: whole files or none."""

from __future__ import annotations

import hashlib
import os
from collections.abc import Mapping
from pathlib import Path

import numpy as np


def cache_dir() -> Path:
    """``$DUALASM_CACHE`` or ``~/.cache/dualasm``."""
    return Path(os.environ.get("DUALASM_CACHE", Path.home() / ".cache" / "dualasm"))


def content_key(*parts: bytes | str | np.ndarray) -> str:
    """A short hex digest of ``parts`` (arrays by their dtype, shape and bytes)."""
    h = hashlib.sha256()
    for p in parts:
        if isinstance(p, np.ndarray):
            h.update(f"{p.dtype}{p.shape}".encode())
            h.update(np.ascontiguousarray(p).tobytes())
        else:
            h.update(p.encode() if isinstance(p, str) else p)
        h.update(b"\0")
    return h.hexdigest()[:16]


def save_arrays(path: Path, arrays: Mapping[str, np.ndarray], *, compressed: bool = False) -> None:
    """Write ``arrays`` to ``path`` (``.npz``) through a file of this process renamed into place,
    so that a reader sees the whole file or none, even with other processes writing it too."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp.npz")
    save = np.savez_compressed if compressed else np.savez
    save(tmp, **arrays)  # pyright: ignore[reportArgumentType]
    tmp.replace(path)
