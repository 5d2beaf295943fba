"""Changing a task file in place without losing what a person wrote in it: its comments, its
order and its layout stay; only the lines that change are rewritten."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

from ..errors import DualasmError
from ..files import read_text, write_text_atomically

_HEADER = re.compile(r"^\s*\[")
_KEY = re.compile(r"^\s*([A-Za-z0-9_-]+)\s*=")


def with_step_thresholds(text: str, thresholds: dict[str, tuple[float, str]], where: str = "task") -> str:
    """``text`` (a task file) with the ``threshold_deg`` of the step adding each part named in
    ``thresholds`` set to its value [deg], the line commented with its note; a step without one
    gets the line after its last key. Steps must be ``[[steps]]`` tables."""
    lines = text.splitlines(keepends=True)
    edits, inserts, found = _edits(lines, _step_blocks(lines), thresholds)
    missing = sorted(set(thresholds) - found)
    if missing:
        raise DualasmError(
            f"{where}: no [[steps]] table adds {', '.join(missing)}; expected one per step (set "
            "threshold_deg there by hand)"
        )
    out = []
    for i, line in enumerate(lines):
        if i in inserts:
            out.append(inserts[i])
        out.append(edits.get(i, line))
    if len(lines) in inserts:
        out.append(("" if not out or out[-1].endswith("\n") else "\n") + inserts[len(lines)])
    result = "".join(out)
    try:
        steps = {s.get("part"): s.get("threshold_deg") for s in tomllib.loads(result).get("steps", [])}
    except tomllib.TOMLDecodeError:
        steps = {}
    if any(steps.get(p) != round(v, 1) for p, (v, _) in thresholds.items()):
        raise DualasmError(f"{where}: its layout defeats an edit line by line; set threshold_deg by hand")
    return result


def _step_blocks(lines: list[str]) -> list[tuple[int, int]]:
    """The ``[[steps]]`` tables: (header line, end line) each."""
    blocks: list[tuple[int, int]] = []
    for i, line in enumerate(lines):
        if _HEADER.match(line):
            if blocks and blocks[-1][1] == -1:
                blocks[-1] = (blocks[-1][0], i)
            if line.split("#")[0].strip() == "[[steps]]":
                blocks.append((i, -1))
    if blocks and blocks[-1][1] == -1:
        blocks[-1] = (blocks[-1][0], len(lines))
    return blocks


def _edits(lines: list[str], blocks, thresholds) -> tuple[dict[int, str], dict[int, str], set[str]]:
    """The lines to replace and to insert (by line number), and the parts whose steps were found."""
    edits: dict[int, str] = {}
    inserts: dict[int, str] = {}
    found = set()
    for head, end in blocks:
        keys = {m.group(1): i for i in range(head + 1, end) if (m := _KEY.match(lines[i]))}
        if "part" not in keys:
            continue
        part = tomllib.loads(lines[keys["part"]].split("#")[0]).get("part")
        if part not in thresholds:
            continue
        found.add(part)
        value, note = thresholds[part]
        new = f"threshold_deg = {value:.1f}" + (f"  # {note}" if note else "") + "\n"
        if "threshold_deg" in keys:
            edits[keys["threshold_deg"]] = new
        else:
            inserts[max(keys.values()) + 1] = new
    return edits, inserts, found


def write_step_thresholds(path: str | Path, thresholds: dict[str, tuple[float, str]]) -> None:
    """Set step thresholds in the task file ``path`` (see :func:`with_step_thresholds`)."""
    write_text_atomically(path, with_step_thresholds(read_text(path), thresholds, str(path)))
