"""Typed reading of TOML tables: every error names the file, the key, what was found and
what is accepted."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from types import EllipsisType
from typing import TypeVar, overload

import numpy as np

from .errors import DualasmError, did_you_mean
from .geometry import Array, pose_from_xyz_rpy

T = TypeVar("T")

_TYPE_NAMES = {
    str: "a string",
    float: "a number",
    int: "an integer",
    bool: "true/false",
    dict: "a table",
    list: "an array",
}


@dataclass(frozen=True)
class Reader:
    """Reads one TOML table at ``key`` (a dotted path such as ``parts[1].start``) of ``file``."""

    file: Path | str
    key: str
    table: Mapping

    def error(self, key: str, found: object, expected: str) -> DualasmError:
        return DualasmError(f"{self.file}: {self.path(key)}: found {found!r}; expected {expected}")

    def path(self, key: str) -> str:
        return f"{self.key}.{key}" if self.key else key

    def check_keys(self, allowed: set[str]) -> None:
        for key in self.table:
            if key not in allowed:
                raise DualasmError(
                    f"{self.file}: {self.path(key)}: unknown key; {did_you_mean(key, allowed)}"
                )

    def get(self, key: str, kind: type[T], default: T | EllipsisType = ...) -> T:
        if key not in self.table:
            if isinstance(default, EllipsisType):
                raise DualasmError(f"{self.file}: {self.path(key)}: missing; expected {_TYPE_NAMES[kind]}")
            return default
        value = self.table[key]
        if kind is float and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if not isinstance(value, kind) or (kind is not bool and isinstance(value, bool)):
            raise self.error(key, value, _TYPE_NAMES[kind])
        return value  # type: ignore[return-value]  # checked above: an instance of kind

    @overload
    def number(
        self,
        key: str,
        default: float,
        *,
        lo: float | None = ...,
        hi: float | None = ...,
        positive: bool = ...,
    ) -> float: ...
    @overload
    def number(
        self,
        key: str,
        default: None = None,
        *,
        lo: float | None = ...,
        hi: float | None = ...,
        positive: bool = ...,
    ) -> float | None: ...
    def number(
        self,
        key: str,
        default: float | None = None,
        *,
        lo: float | None = None,
        hi: float | None = None,
        positive: bool = False,
    ) -> float | None:
        """A finite number (an integer is taken as one); ``None`` when absent without a default."""
        if key not in self.table and default is None:
            return None
        value = self.get(key, float, ... if default is None else default)
        if not math.isfinite(value):
            raise self.error(key, value, "a finite number")
        if positive and not value > 0:
            raise self.error(key, value, "a positive number")
        if (lo is not None and value < lo) or (hi is not None and value > hi):
            span = (
                f"in [{lo}, {hi}]"
                if lo is not None and hi is not None
                else (f">= {lo}" if hi is None else f"<= {hi}")
            )
            raise self.error(key, value, f"a {'positive ' if positive else ''}number {span}")
        return value

    def vector(self, key: str, n: int = 3, default: list | EllipsisType = ...) -> Array:
        value = self.get(key, list, default)
        if len(value) != n or not all(
            isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v) for v in value
        ):
            raise self.error(key, value, f"an array of {n} finite numbers")
        return np.asarray(value, dtype=float)

    def sub(self, key: str, default: dict | EllipsisType = ...) -> Reader:
        return Reader(self.file, self.path(key), self.get(key, dict, default))

    def items(self, key: str) -> list[Reader]:
        rows = self.get(key, list, [])
        out = []
        for i, row in enumerate(rows):
            if not isinstance(row, dict):
                raise DualasmError(f"{self.file}: {self.path(key)}[{i}]: found {row!r}; expected a table")
            out.append(Reader(self.file, f"{self.path(key)}[{i}]", row))
        return out

    def pose(self, key: str) -> Array:
        """A pose table ``{ xyz = [...], rpy_deg = [...] }`` (or ``rpy`` in radians) -> ``(4, 4)``."""
        r = self.sub(key)
        r.check_keys({"xyz", "rpy", "rpy_deg"})
        if "rpy" in r.table and "rpy_deg" in r.table:
            raise r.error("rpy", r.table["rpy"], "either rpy [rad] or rpy_deg [deg], not both")
        xyz = r.vector("xyz")
        if "rpy" in r.table:
            rpy = r.vector("rpy")
        else:
            rpy = np.radians(r.vector("rpy_deg", default=[0.0, 0.0, 0.0]))
        return pose_from_xyz_rpy(xyz, rpy)
