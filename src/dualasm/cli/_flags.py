"""Command-line flags generated from the stage configs: one flag per field, its help the field's
docstring (with its unit) and its default, nested configs as flag groups. A field's flag is its
name with dashes, after its config's prefix (a nested field's name and a dash, unless the
field's metadata gives another ``prefix``; a field's own ``flag`` metadata overrides). A flag
left out keeps the config's default: what the user gave is known (:func:`given_fields`), so a
task's own settings can stand between the defaults and the flags."""

from __future__ import annotations

import argparse
import dataclasses
import re
import types
import typing
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

from ..config import ConfigError, field_docs
from ..errors import DualasmError


@dataclass(frozen=True)
class _Flag:
    path: tuple[str, ...]
    """Field names from the top config down."""
    flag: str
    hint: Any
    default: Any
    doc: str

    @property
    def dest(self) -> str:
        return "cfg__" + "__".join(self.path)


def _fields(cls: type, prefix: str = "", path: tuple[str, ...] = (), defaults: Any = None) -> Iterator:
    """The flags of a config, and ``(name, class, flags)`` for each config nested in it, with the
    defaults of ``defaults`` (an instance: a nested config's defaults are its parent's)."""
    hints = typing.get_type_hints(cls)
    docs = field_docs(cls)
    defaults = cls() if defaults is None else defaults
    for f in dataclasses.fields(cls):
        hint, default = hints[f.name], getattr(defaults, f.name)
        if dataclasses.is_dataclass(hint):
            inner = f.metadata.get("prefix", f"{f.name.replace('_', '-')}-")
            yield (f.name, hint, list(_fields(hint, prefix + inner, (*path, f.name), default)))  # type: ignore[arg-type]
            continue
        flag = f.metadata.get("flag", prefix + f.name.replace("_", "-"))
        yield _Flag((*path, f.name), flag, hint, default, docs.get(f.name, ""))


def add_config_flags(parser: argparse.ArgumentParser, cls: type, title: str | None = None) -> None:
    """Add a flag for every field of the config dataclass ``cls`` (and of the configs in it)."""
    _add(parser, cls.__name__ if title is None else title, cls, list(_fields(cls)))


def _add(parser, title: str, cls: type, items: list) -> None:
    doc = cls.__dict__.get("__doc__") or ""
    summary = "" if doc.startswith(f"{cls.__name__}(") else " ".join(doc.split())  # not dataclass's own
    group = parser.add_argument_group(title, summary or None)
    for item in items:
        if isinstance(item, _Flag):
            _add_flag(group, item)
    for item in items:
        if not isinstance(item, _Flag):
            name, inner, sub = item
            _add(parser, f"{title}.{name}", inner, sub)


def _metavar(f: _Flag, kind: type) -> str:
    """The unit the docstring gives (``[m]`` -> ``M``), else what kind of value."""
    unit = re.search(r"\[([^\]]+)\]", f.doc)
    if unit and kind is not str:
        return unit.group(1).upper().replace(" OR ", "|").replace(" ", "")  # [rad or m] -> RAD|M
    return {int: "N", float: "X", str: "NAME"}.get(kind, "VALUE")


def _add_flag(group, f: _Flag) -> None:
    hint = f.hint
    if typing.get_origin(hint) in (typing.Union, types.UnionType) and type(None) in typing.get_args(hint):
        hint = next(a for a in typing.get_args(hint) if a is not type(None))  # X | None: an X or absent
        f = dataclasses.replace(f, hint=hint)
    origin, args = typing.get_origin(f.hint), typing.get_args(f.hint)
    text = (f.doc or f.path[-1].replace("_", " ")).rstrip(".")
    if f.hint is bool:
        if f.default:
            group.add_argument(
                f"--no-{f.flag}",
                dest=f.dest,
                action="store_false",
                default=None,
                help=f"{text} (default: on)",
            )
        else:
            group.add_argument(
                f"--{f.flag}", dest=f.dest, action="store_true", default=None, help=f"{text} (default: off)"
            )
        return
    shown = " ".join(map(str, f.default)) if isinstance(f.default, tuple) else f.default
    help_text = (f"{text} (default: {shown})" if shown is not None else text).replace("%", "%%")
    if origin is tuple:
        many = len(args) == 2 and args[1] is Ellipsis
        kind = args[0]
        group.add_argument(
            f"--{f.flag}",
            dest=f.dest,
            type=kind,
            nargs="+" if many else len(args),
            default=None,
            metavar=_metavar(f, kind),
            help=help_text,
        )
    elif origin is typing.Literal:
        group.add_argument(
            f"--{f.flag}", dest=f.dest, type=type(args[0]), choices=args, default=None, help=help_text
        )
    else:
        group.add_argument(
            f"--{f.flag}",
            dest=f.dest,
            type=f.hint,
            default=None,
            metavar=_metavar(f, f.hint),
            help=help_text,
        )


def config_from_args(args: argparse.Namespace, cls: type) -> Any:
    """The config ``cls`` the flags of :func:`add_config_flags` give (a flag left out: the
    default); a value a config refuses is reported by its flag."""
    return _build(args, cls(), list(_fields(cls)))


def given_fields(args: argparse.Namespace, cls: type) -> set[tuple[str, ...]]:
    """The fields of ``cls`` (paths of field names from the top) whose flags the user gave."""

    def walk(items: list) -> Iterator[tuple[str, ...]]:
        for item in items:
            if isinstance(item, _Flag):
                if getattr(args, item.dest, None) is not None:
                    yield item.path
            else:
                yield from walk(item[2])

    return set(walk(list(_fields(cls))))


def _build(args: argparse.Namespace, defaults: Any, items: list) -> Any:
    values, flags = {}, {}
    for item in items:
        if isinstance(item, _Flag):
            value = getattr(args, item.dest)
            flags[item.path[-1]] = item
            if value is not None:
                values[item.path[-1]] = tuple(value) if isinstance(value, list) else value
        else:
            values[item[0]] = _build(args, getattr(defaults, item[0]), item[2])
    try:
        return dataclasses.replace(defaults, **values)
    except ConfigError as exc:
        f = flags.get(exc.key)
        if f is None:
            raise
        shown = " ".join(map(str, exc.found)) if isinstance(exc.found, tuple) else exc.found
        raise DualasmError(f"--{f.flag} {shown}: expected {exc.expected}") from None


def whole(least: int, most: int | None = None):
    """An argparse type: a whole number from ``least`` (to ``most``)."""

    def parse(text: str) -> int:
        try:
            n = int(text)
        except ValueError:
            n = None
        if n is None or n < least or (most is not None and n > most):
            span = f">= {least}" if most is None else f"from {least} to {most}"
            raise argparse.ArgumentTypeError(f"{text}: expected a whole number {span}")
        return n

    return parse


def positive(text: str) -> float:
    """An argparse type: a finite number > 0."""
    try:
        x = float(text)
    except ValueError:
        x = float("nan")
    if not 0 < x < float("inf"):
        raise argparse.ArgumentTypeError(f"{text}: expected a finite number > 0")
    return x
