"""The URDF a robot config describes: the file as written (never edited), plus the grippers the
config mounts on its flanges. A mounted gripper is dualasm's parallel-jaw gripper as the
config sizes it: a palm box on the flange at the tool-centre point's frame, and two finger
boxes on prismatic joints (the second mimics the first) that open with the planner's jaws. The
URDF links it replaces (the robot's own hand) keep their joints and lose their geometry."""

from __future__ import annotations

import copy
import json
import logging
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import DualasmError
from ._compose import mesh_sources

if TYPE_CHECKING:
    from ._config import GripperConfig, RobotConfig

#: Link and joint names of a mounted gripper start with this.
MOUNT_PREFIX = "dualasm_"
#: A mounted gripper's colour (its URDF material; the renderer's too).
MOUNT_RGBA = (0.35, 0.35, 0.4, 1.0)
_FILES: dict[tuple, Any] = {}
_BUILT: dict[str, Any] = {}


def finger_joint(side: str) -> str:
    """The joint that opens a mounted gripper's jaws (by half the width; the other finger
    mimics it)."""
    return f"{MOUNT_PREFIX}{side}_finger1_joint"


def load_urdf(path: str | Path) -> Any:
    """A URDF file as yourdfpy reads it, without meshes (read once per file and version)."""
    import yourdfpy

    path = Path(path)
    if not path.is_file():
        raise DualasmError(f"{path}: URDF file not found")
    stat = path.stat()
    key = (str(path.resolve()), stat.st_mtime_ns, stat.st_size)
    if key not in _FILES:
        try:
            _FILES[key] = yourdfpy.URDF.load(str(path), build_scene_graph=False, load_meshes=False)
        except Exception as exc:  # lxml and yourdfpy raise many types
            raise DualasmError(f"{path}: could not parse URDF ({exc})") from exc
    return _FILES[key]


def mount_key(config: RobotConfig) -> str:
    """What the mounted grippers add to the URDF, as text ("" when the config mounts none)."""
    mounts = {
        side: [
            arm.flange,
            np.round(arm.T_flange_tcp, 12).tolist(),
            arm.gripper.stroke,
            list(arm.gripper.palm_size),
            list(arm.gripper.finger_size),
            arm.gripper.finger_tip,
            list(arm.gripper.replaces),
        ]
        for side, arm in config.arms.items()
        if arm.gripper.mounted
    }
    return json.dumps(mounts, sort_keys=True) if mounts else ""


def robot_urdf(config: RobotConfig) -> Any:
    """The URDF of a robot config with its mounted grippers (the file's own object when it
    mounts none; a copy otherwise, built once per file version and mount)."""
    urdf = load_urdf(config.urdf)
    key = mount_key(config)
    if not key:
        return urdf
    full_key = f"{config.urdf}|{config.urdf.stat().st_mtime_ns}|{key}"
    if full_key not in _BUILT:
        import yourdfpy

        robot = copy.deepcopy(urdf.robot)
        for side, arm in config.arms.items():
            if arm.gripper.mounted:
                _mount(robot, config, side)
        _BUILT[full_key] = yourdfpy.URDF(robot=robot, build_scene_graph=False, load_meshes=False)
    return _BUILT[full_key]


def robot_urdf_xml(config: RobotConfig) -> str:
    """:func:`robot_urdf` written out as URDF text (mesh file names as they are)."""
    quiet = logging.getLogger("yourdfpy")  # it warns of every package:// name it cannot resolve
    level = quiet.level
    quiet.setLevel(logging.ERROR)
    try:
        urdf = robot_urdf(config)
        xml = urdf.write_xml_string()  # bytes from yourdfpy
    finally:
        quiet.setLevel(level)
    return _with_mimics(xml.decode() if isinstance(xml, bytes) else xml, urdf.robot.joints)


def _with_mimics(xml: str, joints: list) -> str:
    """``xml`` with each mimic joint's ``<mimic>`` element, which yourdfpy's writer leaves out."""
    import xml.etree.ElementTree as ET

    mimics = {j.name: j.mimic for j in joints if j.mimic is not None}
    if not mimics:
        return xml
    root = ET.fromstring(xml)
    for joint in root.iter("joint"):
        m = mimics.get(joint.get("name", ""))
        if m is not None and joint.find("mimic") is None:
            ET.SubElement(
                joint,
                "mimic",
                joint=m.joint,
                multiplier=repr(float(m.multiplier)),
                offset=repr(float(m.offset)),
            )
    return ET.tostring(root, encoding="unicode", xml_declaration=True)


def robot_urdf_with_meshes(config: RobotConfig) -> Any:
    """:func:`robot_urdf` with its visual meshes loaded and its scene graph built (for viewers:
    a mesh is found as :func:`resolve_mesh` finds it)."""
    import yourdfpy

    return yourdfpy.URDF(
        robot=copy.deepcopy(robot_urdf(config).robot),
        build_scene_graph=True,
        load_meshes=True,
        filename_handler=lambda fname: str(resolve_mesh(fname, config.urdf)),
    )


def _mount(robot: Any, config: RobotConfig, side: str) -> None:
    """Add one arm's mounted gripper to a yourdfpy ``Robot`` (in place)."""
    arm = config.arms[side]
    _strip_replaced(robot, config, side)
    palm, f1, f2 = (f"{MOUNT_PREFIX}{side}_{n}" for n in ("palm", "finger1", "finger2"))
    taken = {link.name for link in robot.links} | {j.name for j in robot.joints}
    clash = sorted(taken & {palm, f1, f2, f"{palm}_joint", finger_joint(side), f"{f2}_joint"})
    if clash:
        raise DualasmError(
            f"{config.source or config.name}: arms.{side}.gripper: the URDF already has {clash}; names "
            f"starting {MOUNT_PREFIX!r} are dualasm's"
        )
    robot.links += _mount_links(arm.gripper, palm, f1, f2)
    robot.joints += _mount_joints(arm.gripper, arm.flange, arm.T_flange_tcp, side, palm, f1, f2)


def _strip_replaced(robot: Any, config: RobotConfig, side: str) -> None:
    """The links the mount replaces (below the flange) lose their geometry, keeping their joints."""
    arm = config.arms[side]
    where = f"{config.source or config.name}: arms.{side}.gripper"
    links = {link.name: link for link in robot.links}
    parent_of = {j.child: j.parent for j in robot.joints}
    if arm.flange not in links:
        raise DualasmError(f"{config.source or config.name}: arms.{side}.flange: no link {arm.flange!r}")
    for name in arm.gripper.replaces:
        if name not in links:
            raise DualasmError(f"{where}.replaces: no link {name!r} in {config.urdf}")
        up = name
        while up in parent_of and up != arm.flange:
            up = parent_of[up]
        if up != arm.flange:
            raise DualasmError(
                f"{where}.replaces: link {name!r} is not below the flange {arm.flange!r} "
                "(only the robot's own hand can be replaced)"
            )
        links[name].collisions, links[name].visuals = [], []


def _mount_links(g: GripperConfig, palm: str, f1: str, f2: str) -> list:
    """The palm (its frame the TCP's) and the two fingers, as boxes of the gripper's sizes."""
    import yourdfpy as y

    fl, ft, fw = g.finger_size
    pd, py, pz = g.palm_size
    material = y.Material(name=f"{MOUNT_PREFIX}gripper", color=y.Color(rgba=np.array(MOUNT_RGBA)))

    def link(name: str, centre: list[float], size: list[float]) -> Any:
        origin = np.eye(4)
        origin[:3, 3] = centre
        box = y.Geometry(box=y.Box(size=np.array(size, dtype=float)))
        return y.Link(
            name=name,
            # the elements' names are not the link's: a viewer names its scene nodes by them
            visuals=[y.Visual(name=f"{name}_box", origin=origin, geometry=box, material=material)],
            collisions=[y.Collision(name=f"{name}_box", origin=origin.copy(), geometry=copy.deepcopy(box))],
        )

    return [
        link(palm, [g.finger_tip - fl - pd / 2, 0.0, 0.0], [pd, py, pz]),
        link(f1, [0.0, ft / 2, 0.0], [fl, ft, fw]),
        link(f2, [0.0, -ft / 2, 0.0], [fl, ft, fw]),
    ]


def _mount_joints(
    g: GripperConfig, flange: str, T_flange_tcp, side: str, palm: str, f1: str, f2: str
) -> list:
    """The palm fixed on the flange at the TCP; the fingers on prismatic joints opening with the
    jaws (each by half the width), the second mimicking the first."""
    import yourdfpy as y

    limit = y.Limit(effort=20.0, velocity=0.1, lower=0.0, upper=g.stroke / 2)
    fingers = np.eye(4)  # both fingers' joints, at the middle of the fingers' length
    fingers[:3, 3] = [g.finger_tip - g.finger_size[0] / 2, 0.0, 0.0]
    return [
        y.Joint(name=f"{palm}_joint", type="fixed", parent=flange, child=palm, origin=T_flange_tcp.copy()),
        y.Joint(
            name=finger_joint(side),
            type="prismatic",
            parent=palm,
            child=f1,
            origin=fingers,
            axis=np.array([0.0, 1.0, 0.0]),
            limit=limit,
        ),
        y.Joint(
            name=f"{f2}_joint",
            type="prismatic",
            parent=palm,
            child=f2,
            origin=fingers.copy(),
            axis=np.array([0.0, -1.0, 0.0]),
            limit=copy.deepcopy(limit),
            mimic=y.Mimic(joint=finger_joint(side), multiplier=1.0, offset=0.0),
        ),
    ]


def resolve_mesh(filename: str, urdf_path: Path) -> Path:
    """A mesh path from a URDF: ``package://pkg/rest`` is searched for upwards from the URDF
    (and from the URDFs a composed one was made from)."""
    if filename.startswith("file://"):
        return Path(filename[7:])
    if filename.startswith("package://"):
        package, _, rest = filename[10:].partition("/")
        # a composed URDF's meshes are where the arms' own URDFs find them
        for source in (urdf_path, *mesh_sources(urdf_path)):
            for folder in source.resolve().parents:
                for candidate in (folder / package / rest, folder / rest):
                    if candidate.is_file():
                        return candidate
        raise DualasmError(f"{urdf_path}: mesh {filename} not found above the URDF")
    path = Path(filename)
    return path if path.is_absolute() else urdf_path.parent / path
