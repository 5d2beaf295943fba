"""What every stage config shares: checks of its values when it is made, and the documentation of
its fields (the docstring under each field), from which the command line is generated."""

from __future__ import annotations

import ast
import dataclasses
import functools
import inspect
import math
import textwrap
from collections.abc import Iterable, Mapping

from .errors import DualasmError


class ConfigError(DualasmError):
    """A config value out of range: ``key`` names the field, so a caller can name its flag."""

    def __init__(self, key: str, found: object, expected: str):
        super().__init__(f"{key}: found {found!r}; expected {expected}")
        self.key, self.found, self.expected = key, found, expected


def config_error(key: str, found: object, expected: str) -> ConfigError:
    return ConfigError(key, found, expected)


def check_fields(
    config: object,
    *,
    positive: Iterable[str] = (),
    non_negative: Iterable[str] = (),
    choices: Mapping[str, Iterable[object]] | None = None,
) -> None:
    """Raise :class:`ConfigError` for the first bad field of a config dataclass: every number
    finite (no NaN, no infinity), the ``positive`` ones > 0, the ``non_negative`` ones >= 0,
    and the ``choices`` ones among their values."""
    for f in dataclasses.fields(config):  # type: ignore[arg-type]
        value = getattr(config, f.name)
        numbers = value if isinstance(value, tuple) else (value,)
        for v in numbers:
            if isinstance(v, float) and not math.isfinite(v):
                raise ConfigError(f.name, value, "a finite number")
    for name in positive:
        if not getattr(config, name) > 0:
            raise ConfigError(name, getattr(config, name), "a number > 0")
    for name in non_negative:
        if not getattr(config, name) >= 0:
            raise ConfigError(name, getattr(config, name), "a number >= 0")
    for name, values in (choices or {}).items():
        allowed = tuple(values)
        if getattr(config, name) not in allowed:
            raise ConfigError(name, getattr(config, name), f"one of {', '.join(map(str, allowed))}")


@functools.cache
def field_docs(cls: type) -> dict[str, str]:
    """The docstring written under each field of a dataclass, by field name (one line each)."""
    docs: dict[str, str] = {}
    for klass in reversed(cls.__mro__):
        if not dataclasses.is_dataclass(klass):
            continue
        try:
            source = textwrap.dedent(inspect.getsource(klass))
        except (OSError, TypeError):
            continue
        body = ast.parse(source).body[0]
        assert isinstance(body, ast.ClassDef)
        for stmt, after in zip(body.body, [*body.body[1:], None], strict=True):
            if isinstance(stmt, ast.AnnAssign) and isinstance(stmt.target, ast.Name):
                if (
                    isinstance(after, ast.Expr)
                    and isinstance(after.value, ast.Constant)
                    and isinstance(after.value.value, str)
                ):
                    docs[stmt.target.id] = " ".join(after.value.value.split())
    return docs
