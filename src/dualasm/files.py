"""Reading the files dualasm takes in (task files, robot configs, plan bundles): any file that
cannot be read as what it should be is a :class:`DualasmError` naming the file and why."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

from .errors import DualasmError


def read_text(path: str | Path) -> str:
    """The file's text, which must be UTF-8."""
    path = Path(path)
    try:
        return path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise DualasmError(f"{path}: not UTF-8 text (byte {exc.start}); expected a text file") from None
    except IsADirectoryError:
        raise DualasmError(f"{path}: is a folder; expected a file") from None
    except OSError as exc:
        raise DualasmError(f"{path}: cannot be read ({exc.strerror or exc})") from None


def read_toml(path: str | Path) -> dict:
    try:
        return tomllib.loads(read_text(path))
    except tomllib.TOMLDecodeError as exc:
        raise DualasmError(f"{path}: not valid TOML ({exc})") from None
    except RecursionError:
        raise DualasmError(f"{path}: nested too deeply to be a TOML file dualasm reads") from None


def read_json(path: str | Path) -> object:
    """JSON without NaN or infinity (which JSON does not have)."""

    def refuse(constant: str) -> float:
        raise DualasmError(f"{path}: holds {constant}; expected finite numbers (JSON has no {constant})")

    try:
        return json.loads(read_text(path), parse_constant=refuse)
    except json.JSONDecodeError as exc:
        raise DualasmError(f"{path}: not valid JSON ({exc})") from None
    except RecursionError:
        raise DualasmError(f"{path}: nested too deeply to be a file dualasm wrote") from None


def write_text_atomically(path: str | Path, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` whole or not at all: into a hidden file beside it, then
    moved in its place."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp")
    try:
        tmp.write_text(text, encoding="utf-8")
        tmp.replace(path)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise DualasmError(f"{path}: cannot be written ({exc.strerror or exc})") from None


#: The built-in tasks' folder: their files, meshes and pieces.
BUILTIN_TASKS = Path(__file__).parent / "task" / "builtin"


def builtin_task_files() -> dict[str, Path]:
    """Built-in task names and their files (found without importing the task package)."""
    return {f.stem: f for f in BUILTIN_TASKS.iterdir() if f.suffix == ".toml"}
