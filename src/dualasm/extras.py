"""Optional dependencies: each imported where it is needed, or an error that names the extra to
install (one line, no traceback)."""

from __future__ import annotations

import importlib
import os
from types import ModuleType

from .errors import DualasmError

#: Module -> the extra of ``pyproject.toml`` that installs it.
EXTRAS = {
    "imageio": "viz",
    "imageio.v2": "viz",
    "viser": "viz",
    "yourdfpy": "viz",
    "rosbags": "export",
    "rosbags.rosbag2": "export",
    "rosbags.typesys": "export",
    "pinocchio": "bench",
    "matplotlib": "bench",
    "matplotlib.pyplot": "bench",
    "ray": "ray",
    "example_robot_data": "robots",
}


def require(module: str, what: str) -> ModuleType:
    """``module`` imported, or a :class:`DualasmError` saying that ``what`` (a command or a
    feature) needs it and which extra installs it."""
    try:
        return importlib.import_module(module)
    except ImportError:
        top = module.split(".", maxsplit=1)[0]
        extra = EXTRAS.get(module) or EXTRAS.get(top)
        how = f"pip install 'dualasm[{extra}]'" if extra else f"pip install {top}"
        raise DualasmError(f"{what} needs {top}, which is not installed: {how}") from None


def mujoco() -> ModuleType:
    """MuJoCo (a dependency of dualasm), set to render offscreen on the CPU (no display)."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    return require("mujoco", "physics (verify, probe, render)")
