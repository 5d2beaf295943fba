"""The commands the README and the docs show are the command line's: every command exists and
every flag they give is one of its flags (a page that drifts from the code fails here)."""

import argparse
import re
from pathlib import Path

import pytest

from dualasm.cli import build_parser

ROOT = Path(__file__).parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


def _shown(text: str) -> list[str]:
    """The `dualasm …` commands in a page: inline code and lines of its bash blocks."""
    inline = re.findall(r"`(?:\.venv/bin/)?(dualasm [^`]+)`", text)
    blocks = re.findall(r"```bash\n(.*?)```", text, flags=re.S)
    lines = [m for b in blocks for m in re.findall(r"(?:\.venv/bin/)?(dualasm [^#;&\n]+)", b)]
    return [c.split(r"\|")[0].strip() for c in inline + lines if "…" not in c and "COMMAND" not in c]


def _sub(parser: argparse.ArgumentParser, words: list[str]) -> tuple[argparse.ArgumentParser, list[str]]:
    """The (sub)parser the leading words name, and the words left."""
    while words:
        subs = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
        if not subs or words[0] not in subs[0].choices:
            break
        parser, words = subs[0].choices[words[0]], words[1:]
    return parser, words


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_the_commands_a_page_shows_exist_with_their_flags(page):
    parser = build_parser()
    shown = _shown(page.read_text())
    for command in shown:
        words = command.split()[1:]
        sub, rest = _sub(parser, words)
        assert sub is not parser, f"{page.name}: {command!r}: no such command"
        flags = {w.split("=")[0] for w in rest if w.startswith("--")}
        unknown = flags - set(sub._option_string_actions)
        assert not unknown, f"{page.name}: {command!r}: no flag {sorted(unknown)}"


def test_the_pages_show_commands():
    assert len([c for p in PAGES for c in _shown(p.read_text())]) > 40
