"""Where a bundle may be written, and writing it so that nothing is lost: the bundle is built in
a temporary folder beside the target and renamed into place when complete, so an interrupted
or failed write leaves every earlier file as it was. A bundle never replaces anything but an
empty folder or (when asked to) another bundle, and never a folder holding its own inputs."""

from __future__ import annotations

import shutil
import tempfile
from collections.abc import Callable, Iterable
from pathlib import Path

from ..errors import DualasmError
from ..files import read_json
from ..task import Task
from ._schema import FORMAT


def is_bundle(folder: Path) -> bool:
    """Whether ``folder`` holds a ``plan.json`` of this format (a bundle dualasm wrote)."""
    path = folder / "plan.json"
    try:
        data = read_json(path) if path.is_file() else None
    except DualasmError:
        return False
    return isinstance(data, dict) and data.get("format") == FORMAT


def task_inputs(task: Task) -> list[Path]:
    """The files a task was read from: the task file, its meshes and a robot config it names."""
    out = [task.source] if task.source is not None else []
    out += [f for p in task.parts for f in (p.mesh_file, p.pieces_file) if f is not None]
    robot = Path(task.robot)
    if robot.suffix == ".toml" and robot.is_file():
        out.append(robot)
    return [Path(p) for p in out]


def check_out_folder(folder: str | Path, *, force: bool = False, inputs: Iterable[Path] = ()) -> Path:
    """The folder a bundle may be written to (resolved through symlinks), or an error saying
    why not: an empty name, a file, a folder holding anything but a bundle, a bundle (unless
    ``force``), or a folder that holds one of the ``inputs`` (never, even with ``force``)."""
    if str(folder).strip() == "":
        raise DualasmError("--out: found an empty folder name; expected the folder for the bundle")
    target = Path(folder).expanduser().resolve()
    for given in inputs:
        path = Path(given).resolve()
        if path == target or target in path.parents:
            raise DualasmError(
                f"--out {folder}: holds {path}, an input of this task; expected a folder of its own "
                "(the bundle would replace its own inputs)"
            )
    if not target.exists():
        ancestor = next(a for a in target.parents if a.exists())  # the folders below it are created
        if not ancestor.is_dir():
            raise DualasmError(
                f"--out {folder}: {ancestor} is a file; expected folders on the way to the bundle"
            )
        return target
    if not target.is_dir():
        raise DualasmError(f"--out {folder}: is a file; expected a folder for the bundle")
    if not any(target.iterdir()):
        return target
    if not is_bundle(target):
        raise DualasmError(
            f"--out {folder}: holds files that are not a dualasm bundle; expected a new or empty folder"
        )
    if not force:
        raise DualasmError(f"--out {folder}: holds a bundle already; pass --force to replace it")
    return target


def write_atomically(target: Path, write: Callable[[Path], None]) -> None:
    """Run ``write(folder)`` into a temporary folder beside ``target``, then put it in place of
    ``target`` (an earlier bundle or empty folder there is removed only once the new one is
    complete). On any failure or interruption the temporary folder is removed and ``target``
    is left as it was."""
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".partial", dir=target.parent))
    except OSError as exc:
        raise DualasmError(f"--out {target}: cannot write beside it ({exc.strerror})") from None
    old = None
    try:
        write(tmp)
        if target.exists():
            old = target.with_name(f"{tmp.name.removesuffix('.partial')}.old")
            target.rename(old)
        tmp.rename(target)
    except BaseException as exc:  # a full disk, a read-only folder, Ctrl-C: as it was
        if old is not None and not target.exists():
            old.rename(target)
        if isinstance(exc, OSError):
            reason = exc.strerror or str(exc)
            raise DualasmError(
                f"--out {target}: could not write the bundle ({reason}); nothing changed"
            ) from None
        raise
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)
