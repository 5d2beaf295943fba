"""A robot made of single arms: each arm's URDF, its links, joints and materials renamed with a
prefix, fixed at its base pose on a common ``world`` link, written out as one URDF (the set-up
most labs have: two Franka Panda arms beside each other). The file is written once per content
into the cache; its meshes keep the names their URDFs give them and are found from those
URDFs' folders (:func:`mesh_sources`)."""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..cache import cache_dir, content_key
from ..errors import DualasmError
from ..geometry import Array, matrix_to_rpy

#: The link both arms' bases are fixed to.
WORLD = "world"
#: Per composed URDF (resolved path), the URDFs it was made from: where its meshes are found.
_SOURCES: dict[Path, tuple[Path, ...]] = {}


@dataclass(frozen=True)
class ArmSource:
    """One arm of a composed robot: its URDF, the prefix its names get and its base pose."""

    urdf: Path
    prefix: str
    T_world_base: Array
    """The URDF's root link in the world frame (4x4)."""


def composed_urdf(name: str, sources: list[ArmSource]) -> Path:
    """The URDF of ``sources`` composed on one ``world`` link, as a file in the cache (written
    when its content is new)."""
    xml = composed_xml(name, sources)
    path = cache_dir() / "robots" / f"{name}-{content_key(xml)}.urdf"
    if not path.is_file():
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
        tmp.write_text(xml, encoding="utf-8")
        tmp.replace(path)
    _SOURCES[path.resolve()] = tuple(s.urdf for s in sources)
    return path


def mesh_sources(urdf: Path) -> tuple[Path, ...]:
    """The URDFs a composed URDF was made from (none for any other file)."""
    return _SOURCES.get(urdf.resolve(), ())


def composed_xml(name: str, sources: list[ArmSource]) -> str:
    """The composed URDF as text: each source's elements as written (mimic joints,
    transmissions and all), their names prefixed, and a fixed joint from ``world`` to each root."""
    robot = ET.Element("robot", name=name)
    ET.SubElement(robot, "link", name=WORLD)
    for s in sources:
        try:
            arm = ET.parse(s.urdf).getroot()
        except (OSError, ET.ParseError) as exc:
            raise DualasmError(f"{s.urdf}: could not read URDF ({exc})") from exc
        links = {e.get("name", "") for e in arm.iter("link")} - {""}
        children = {c.get("link", "") for j in arm.iter("joint") if (c := j.find("child")) is not None}
        roots = sorted(links - children)
        if len(roots) != 1:
            raise DualasmError(f"{s.urdf}: expected one root link to fix at the base pose, found {roots}")
        base = ET.SubElement(robot, "joint", name=f"{s.prefix}base_joint", type="fixed")
        ET.SubElement(base, "parent", link=WORLD)
        ET.SubElement(base, "child", link=s.prefix + roots[0])
        xyz, rpy = s.T_world_base[:3, 3], matrix_to_rpy(s.T_world_base[:3, :3])
        ET.SubElement(base, "origin", xyz=_numbers(xyz), rpy=_numbers(rpy))
        for element in arm:
            _prefix(element, s.prefix)
            robot.append(element)
    names = [e.get("name", "") for e in robot if e.tag in ("link", "joint")]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise DualasmError(f"robot {name}: the arms' prefixes leave names twice: {twice[:5]}")
    ET.indent(robot)
    return ET.tostring(robot, encoding="unicode") + "\n"


#: Per element tag (at any depth below a source's top-level element), the attribute naming a
#: link, joint, material or actuator of that source.
_NAMES = {
    "link": "name",
    "joint": "name",
    "material": "name",
    "parent": "link",
    "child": "link",
    "mimic": "joint",
    "actuator": "name",
    "transmission": "name",
}


def _prefix(element: ET.Element, prefix: str) -> None:
    """Every name in ``element`` and below it with ``prefix`` (in place); a Gazebo element's
    ``reference`` too."""
    for e in element.iter():
        attribute = "reference" if e.tag == "gazebo" else _NAMES.get(e.tag)
        if attribute and e.get(attribute):
            e.set(attribute, prefix + e.get(attribute, ""))


def _numbers(v: Array) -> str:
    return " ".join(repr(float(x) + 0.0) for x in np.asarray(v, dtype=float))  # no "-0.0"
