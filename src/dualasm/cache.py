"""Where dualasm keeps what it computes once and reuses (sphere models, G-A spaces, convex
pieces of meshes), and how it writes there: whole files or none."""

from __future__ import annotations

import hashlib
import os
from collections import OrderedDict
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Generic, TypeVar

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


V = TypeVar("V")


class Memo(Generic[V]):
    """What this process computed, by content key, the ``size`` most recently used kept: for
    work that a command repeats on the same meshes (each reload of a task file it wrote)."""

    def __init__(self, size: int) -> None:
        self.size = size
        self._kept: OrderedDict[str, V] = OrderedDict()

    def get(self, key: str, make: Callable[[], V]) -> V:
        if key in self._kept:
            self._kept.move_to_end(key)
            return self._kept[key]
        value = make()
        self._kept[key] = value
        if len(self._kept) > self.size:
            self._kept.popitem(last=False)
        return value


def save_arrays(path: Path, arrays: Mapping[str, np.ndarray], *, compressed: bool = False) -> None:
    """Write ``arrays`` to ``path`` (``.npz``) through a file of this process renamed into place,
    so that a reader sees the whole file or none, even with other processes writing it too."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp.npz")
    save = np.savez_compressed if compressed else np.savez
    save(tmp, **arrays)  # pyright: ignore[reportArgumentType]
    tmp.replace(path)
