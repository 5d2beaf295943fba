"""The physics settings: their defaults, and the configs a user sets (the command line is
generated from them; this module imports nothing heavy, so building it stays quick)."""

from dataclasses import dataclass, field

from ..config import check_fields, config_error

#: Coulomb friction between parts, and between parts and the table (the paper's printed parts).
FRICTION = 0.5
#: Physics step [s].
TIMESTEP = 0.002
#: A replay's first physics step [s]: twice as fast; its verdict stands where every judged seat
#: keeps within :data:`CLEAR_SHARE` of the tolerances, else the plan is replayed at
#: :data:`TIMESTEP`, whose verdict stands.
FIRST_TIMESTEP = 0.004
CLEAR_SHARE = 0.5
#: MuJoCo's ratio of frictional to normal constraint impedance. At 1 (its default) soft contacts
#: creep: a ring on a branch 15 degrees below horizontal slid 11 mm in 30 s where friction holds
#: it; at 10 (MuJoCo's advice for elliptic cones) it stays, at no extra cost.
IMPRATIO = 10.0
#: How stiff contacts are: MuJoCo's (time constant [s], damping ratio). At its default 0.02 s a
#: post levered by the beam on it sank 0.4 mm into its mortise's walls and leaned 6 deg where
#: the CAD's 0.25 mm clearance lets it lean 2.3 (the beam left its seat); at 0.01 it sinks
#: 0.12 mm and leans 3.1. As stiff as the hands' welds (0.005), a plug meeting its slot's wall
#: jammed 9 mm short of its seat: contacts softer than the grip let the walls guide a held part,
#: as a compliant grip does.
CONTACT_SOLREF = (0.01, 1.0)
#: How stiff a closed hand's weld is: MuJoCo's (time constant [s], damping ratio).
WELD_SOLREF = (0.005, 1.0)
#: A placed part has left its seat when its centre of mass moves this far [m] from it, relative
#: to the base, or turns this far [deg].
TOLERANCE_M, TOLERANCE_DEG = 0.005, 10.0
#: Held still after the last waypoint, before the final poses are read [s].
SETTLE_S = 1.0
#: Mates' convex pieces reaching deeper than this into each other at the assembled pose [m] make a
#: seat unverifiable: the simulator would push the part out where the CAD has none.
OVERLAP_M = 0.0005
#: ASAP's stability rule (displacement after settling against 0.2 in its centimetre data) [m].
ASAP_DISPLACEMENT_M = 0.002
#: Probe: how fast gravity turns [deg/s] (slow enough to be quasi-static), about how many axes
#: across the removal direction, and the suggested threshold's margin above the angle at which
#: the part left [deg].
RATE_DEG_S, AZIMUTHS, MARGIN_DEG = 5.0, 4, 10.0


@dataclass(frozen=True)
class PhysicsConfig:
    """How parts behave in MuJoCo and when a part has left its seat."""

    friction: float = FRICTION
    """Coulomb friction between parts and with the table [mu]."""
    tolerance_mm: float = TOLERANCE_M * 1e3
    """A part has left its seat when its centre of mass is this far from it, relative to the
    base [mm] ..."""
    tolerance_deg: float = TOLERANCE_DEG
    """... or when its removal axis has tilted this far from the seat's [deg]."""
    timestep: float = TIMESTEP
    """Physics step [s]."""

    def __post_init__(self) -> None:
        check_fields(self, positive=("friction", "tolerance_mm", "tolerance_deg", "timestep"))


@dataclass(frozen=True)
class ReplayConfig:
    """A plan replayed in physics (``dualasm verify``, ``plan --verify``)."""

    physics: PhysicsConfig = field(default_factory=PhysicsConfig, metadata={"prefix": ""})
    settle: float = SETTLE_S
    """Time held still after the last waypoint before the final poses are read [s]."""
    overlap_mm: float = OVERLAP_M * 1e3
    """Mates' convex pieces reaching deeper than this into each other at the assembled pose make
    the seat unverifiable: kept on its seat, not judged [mm]."""
    first_timestep: float = FIRST_TIMESTEP
    """The plan is first replayed at this physics step [s]; unless every judged seat keeps within
    half the tolerances there, it is replayed again at ``timestep``, whose verdict stands (0 or a
    step no coarser than ``timestep``: once, at ``timestep``)."""

    def __post_init__(self) -> None:
        check_fields(self, positive=("overlap_mm",), non_negative=("settle", "first_timestep"))


@dataclass(frozen=True)
class ProbeConfig:
    """Each step's part tilted out of its seat (``dualasm probe``)."""

    physics: PhysicsConfig = field(default_factory=PhysicsConfig, metadata={"prefix": ""})
    rate: float = RATE_DEG_S
    """How fast gravity turns [deg/s] (slow enough to be quasi-static)."""
    axes: int = AZIMUTHS
    """Tilting axes across the removal direction, one run each."""
    margin_deg: float = MARGIN_DEG
    """Suggested threshold = the angle at which the part left + this [deg]."""

    def __post_init__(self) -> None:
        check_fields(self, positive=("rate",))
        if not 1 <= self.axes <= 36:
            raise config_error("axes", self.axes, "a whole number from 1 to 36")
