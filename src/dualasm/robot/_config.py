"""The robot config (TOML): which URDF, the planned joints of each arm, flanges, tool-centre
points, grippers, home configuration and the table."""

from __future__ import annotations

from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path

from ..errors import DualasmError, did_you_mean
from ..files import read_toml
from ..geometry import Array
from ..toml_reader import Reader
from ._compose import ArmSource, composed_urdf
from ._urdf import finger_joint

ARMS = ("left", "right")
#: The built-in robots' configs, URDFs and shipped sphere models.
ROBOT_DATA = Path(__file__).parent / "data"


@dataclass(frozen=True)
class GripperConfig:
    """A parallel-jaw gripper in the TCP frame: x = approach, y = closing axis, z = finger width."""

    stroke: float
    """Largest jaw opening [m]."""
    palm_size: Array = field(repr=False)
    """Palm box (x depth along the approach, y, z) [m], directly behind the fingers."""
    finger_size: Array = field(repr=False)
    """One finger box (x along approach, y thickness, z width) [m]."""
    finger_tip: float = 0.01
    """How far the finger tips reach beyond the TCP along x [m]; the palm sits behind the fingers."""
    joints: tuple[str, ...] = ()
    """URDF joints that open the jaws (each by half the width), if the URDF models them."""
    closed_width: float = 0.0
    """The jaws' gap with those joints at 0 [m]: each joint opens by half of what the width
    exceeds it by (Baxter's fingers, say, leave 16 mm between their pads when closed)."""
    mounted: bool = False
    """dualasm adds this gripper to the flange as boxes of these sizes (palm and two fingers,
    the palm's frame the TCP's), in place of the robot's own hand (see ``robot._urdf``)."""
    replaces: tuple[str, ...] = ()
    """URDF links below the flange whose geometry a mounted gripper takes the place of."""


@dataclass(frozen=True)
class ArmConfig:
    name: str
    joints: tuple[str, ...]
    flange: str
    T_flange_tcp: Array = field(repr=False)
    home: Array = field(repr=False)
    gripper: GripperConfig


@dataclass(frozen=True)
class TableConfig:
    height: float
    """Table top z in the world frame [m]."""
    center: Array = field(repr=False)
    """xy of the table top's centre [m]."""
    size: Array = field(repr=False)
    """x, y extent [m]."""
    thickness: float


@dataclass(frozen=True)
class RobotConfig:
    name: str
    urdf: Path
    waist: tuple[str, ...]
    waist_home: Array = field(repr=False)
    arms: dict[str, ArmConfig]
    table: TableConfig
    fixed: dict[str, float]
    """Values of the URDF's other movable joints (head, fingers) [rad or m]; default 0."""
    source: Path | None = None
    composed: bool = False
    """``urdf`` was composed of single arms' URDFs by the config (``[compose]``), in the cache."""

    @classmethod
    def load(cls, name_or_path: str | Path) -> RobotConfig:
        path = resolve_robot(name_or_path)
        data = read_toml(path)
        top = Reader(path, "", data)
        top.check_keys({"name", "urdf", "compose", "waist", "arms", "table", "fixed"})
        waist = top.sub("waist", {})
        waist.check_keys({"joints", "home"})
        w_joints = tuple(waist.get("joints", list, []))
        arms_r = top.sub("arms")
        arms_r.check_keys(set(ARMS))
        arms = {side: _arm(arms_r.sub(side), side) for side in ARMS}
        tr = top.sub("table")
        tr.check_keys({"height", "center", "size", "thickness"})
        height = tr.number("height", lo=-2.0, hi=2.0)
        if height is None:
            raise tr.error("height", "nothing", "the table top's z in the world frame [m], in [-2, 2]")
        table = TableConfig(
            height,
            tr.vector("center", 2),
            tr.vector("size", 2),
            tr.number("thickness", 0.03, positive=True),
        )
        fixed_r = top.sub("fixed", {})
        fixed = {k: fixed_r.get(k, float) for k in fixed_r.table}
        for side, arm in arms.items():  # a mounted gripper is open where no width is given
            if arm.gripper.mounted:
                fixed.setdefault(finger_joint(side), arm.gripper.stroke / 2)
        return cls(
            name=top.get("name", str, path.stem),
            urdf=_composed(top, path) if "compose" in top.table else _urdf(top, path),
            waist=w_joints,
            waist_home=waist.vector("home", len(w_joints), [0.0] * len(w_joints)),
            arms=arms,
            table=table,
            fixed=fixed,
            source=path,
            composed="compose" in top.table,
        )


#: ``urdf = "python-package://NAME/PATH"``: the file PATH ends with inside the installed Python
#: distribution NAME (a robot description package, e.g. example-robot-data), wherever pip put it.
PACKAGE_URL = "python-package://"
#: The extra of dualasm that installs a robot description package.
EXTRAS = {"example-robot-data": "robots"}


def _composed(r: Reader, path: Path) -> Path:
    """The URDF of ``[compose.NAME]`` tables (each an arm's ``urdf``, the ``prefix`` of its
    names and its ``base`` pose in the world), composed on one world link (``robot._compose``)."""
    if "urdf" in r.table:
        raise r.error("urdf", r.table["urdf"], "nothing beside [compose] (the composed URDF is the robot's)")
    tables = r.sub("compose")
    if not tables.table:
        raise r.error("compose", {}, "one table per arm: urdf, prefix and base")
    sources = []
    for key in tables.table:
        arm = tables.sub(key)
        arm.check_keys({"urdf", "prefix", "base"})
        sources.append(ArmSource(_urdf(arm, path), arm.get("prefix", str), arm.pose("base")))
    prefixes = [s.prefix for s in sources]
    if len(set(prefixes)) != len(prefixes):
        raise tables.error(list(tables.table)[-1], prefixes, "a different prefix for each arm")
    return composed_urdf(r.get("name", str, path.stem), sources)


def _urdf(r: Reader, path: Path) -> Path:
    """The URDF a config names: a path relative to the config, or a file of an installed package."""
    value = r.get("urdf", str)
    if not value.startswith(PACKAGE_URL):
        return (path.parent / value).resolve()
    name, _, inner = value.removeprefix(PACKAGE_URL).partition("/")
    try:
        dist = metadata.distribution(name)
    except metadata.PackageNotFoundError:
        extra = f'; for the built-in robots: pip install "dualasm[{EXTRAS[name]}]"' if name in EXTRAS else ""
        raise r.error(
            "urdf", value, f"the Python package {name!r} installed (pip install {name}{extra})"
        ) from None
    for f in dist.files or ():
        if inner and f.as_posix().endswith(f"/{inner}"):
            return Path(str(dist.locate_file(f))).resolve()
    raise r.error("urdf", value, f"a file ending in {inner!r} in the installed package {name!r}")


def _arm(r: Reader, side: str) -> ArmConfig:
    r.check_keys({"joints", "flange", "tcp_xyz", "tcp_rpy", "home", "gripper"})
    joints = r.get("joints", list)
    if not joints or not all(isinstance(j, str) for j in joints):
        raise r.error("joints", joints, "a non-empty array of URDF joint names")
    from ..geometry import pose_from_xyz_rpy

    g = r.sub("gripper")
    g.check_keys(
        {"stroke", "palm_size", "finger_size", "finger_tip", "joints", "closed_width", "mounted", "replaces"}
    )
    stroke = g.number("stroke", positive=True)
    if stroke is None:
        raise g.error("stroke", "nothing", "the jaws' stroke [m], a positive number")
    mounted = bool(g.get("mounted", bool, False))
    replaces = g.get("replaces", list, [])
    if not all(isinstance(n, str) for n in replaces):
        raise g.error("replaces", replaces, "an array of URDF link names")
    if replaces and not mounted:
        raise g.error(
            "replaces", replaces, "nothing unless mounted = true (it names what the mount replaces)"
        )
    jaws = tuple(g.get("joints", list, []))
    if mounted and jaws:
        raise g.error("joints", list(jaws), "nothing: a mounted gripper's jaws are dualasm's own joints")
    if mounted and "closed_width" in g.table:
        raise g.error("closed_width", g.table["closed_width"], "nothing: a mounted gripper closes to 0")
    gripper = GripperConfig(
        stroke,
        g.vector("palm_size"),
        g.vector("finger_size"),
        g.number("finger_tip", 0.01, lo=-1.0, hi=1.0),
        (finger_joint(side),) if mounted else jaws,
        g.number("closed_width", 0.0, lo=0.0, hi=stroke),
        mounted,
        tuple(replaces),
    )
    return ArmConfig(
        name=side,
        joints=tuple(joints),
        flange=r.get("flange", str),
        T_flange_tcp=pose_from_xyz_rpy(r.vector("tcp_xyz"), r.vector("tcp_rpy", default=[0.0, 0.0, 0.0])),
        home=r.vector("home", len(joints)),
        gripper=gripper,
    )


def builtin_robots() -> dict[str, Path]:
    return {f.stem: f for f in ROBOT_DATA.iterdir() if f.suffix == ".toml"}


def resolve_robot(name_or_path: str | Path) -> Path:
    path = Path(name_or_path)
    if path.is_file():
        return path
    robots = builtin_robots()
    if str(name_or_path) in robots:
        return robots[str(name_or_path)]
    raise DualasmError(
        f"robot {str(name_or_path)!r} is neither a robot config file nor a built-in robot; "
        f"{did_you_mean(str(name_or_path), robots)}"
    )
