"""Physics verification in MuJoCo (a leaf): a plan bundle replayed with the parts as free bodies
of their convex pieces (``replay``, ``dualasm verify``), and gravity thresholds derived by
tilting each step's part out of its seat (``probe_task``, ``dualasm probe``).

The names below load on first use, so that building the command line (which reads the physics
flags' defaults from :mod:`dualasm.sim._settings`) stays quick."""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..lazy import lazy_getattr

if TYPE_CHECKING:
    from ._model import World as World
    from ._model import build_world as build_world
    from ._probe import ProbeResult as ProbeResult
    from ._probe import probe_task as probe_task
    from ._probe import tilt_until_left as tilt_until_left
    from ._replay import Departure as Departure
    from ._replay import Frame as Frame
    from ._replay import PhysicsJudge as PhysicsJudge
    from ._replay import Seat as Seat
    from ._replay import VerifyReport as VerifyReport
    from ._replay import describe as describe
    from ._replay import interpolate_poses as interpolate_poses
    from ._replay import replay as replay
    from ._replay import seat_errors as seat_errors
    from ._settings import PhysicsConfig as PhysicsConfig
    from ._settings import ProbeConfig as ProbeConfig
    from ._settings import ReplayConfig as ReplayConfig

_WHERE = {
    "World": "_model",
    "build_world": "_model",
    "ProbeResult": "_probe",
    "probe_task": "_probe",
    "tilt_until_left": "_probe",
    "Departure": "_replay",
    "Frame": "_replay",
    "PhysicsJudge": "_replay",
    "Seat": "_replay",
    "VerifyReport": "_replay",
    "describe": "_replay",
    "interpolate_poses": "_replay",
    "replay": "_replay",
    "seat_errors": "_replay",
    "PhysicsConfig": "_settings",
    "ProbeConfig": "_settings",
    "ReplayConfig": "_settings",
}


__getattr__ = lazy_getattr(__name__, _WHERE)
