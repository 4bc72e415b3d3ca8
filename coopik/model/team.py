"""Teams: several robots, each from its own model, composed into one URDF and so one Pinocchio model.

Each member's description is expanded (xacro) and validated like any model, every link,
joint and material name gets the member's prefix, and its root link is attached to the
team's ``world`` link at the member's pose, by a fixed joint (``base: fixed``, the model's own
root stays as it is) or by a planar or floating joint that makes a fixed-base model mobile
(``base: planar`` / ``floating``; its decision variables are then the root's x, y, theta, or
x, y, z, roll, pitch, yaw, relative to the pose). The composed URDF is one model source, so the
kinematics, the viewer and saved runs treat a team like any robot.

A URDF's planar or floating joint carries no velocity limit Pinocchio reads, and no URDF joint
an acceleration limit, so a mobile base's limits for timing (:func:`coopik.retime`) are team
settings: ``base_velocity`` and ``base_acceleration``, each [linear, angular], defaulting to
:data:`BASE_VELOCITY` and :data:`BASE_ACCELERATION`.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from coopik.exceptions import ModelError
from coopik.model.shipped import youbot_xacro_path

if TYPE_CHECKING:
    from coopik.model.description import ModelSource

__all__ = [
    "TeamMember",
    "BASES",
    "YOUBOT",
    "BASE_VELOCITY",
    "BASE_ACCELERATION",
    "compose_team",
    "youbot_xacro_path",
]

BASES = ("fixed", "planar", "floating")
YOUBOT = "youbot"  # the model name of the project's single youBot (see coopik.model.shipped)
# a mobile base's limits when the team gives none: a walking pace and a quarter turn in about
# 1.5 s, the order of the youBot's own (0.8 m/s, 1 rad/s) and of TIAGo's base (1 m/s)
BASE_VELOCITY = (0.5, 1.0)  # [m/s, rad/s] linear (x, y, z) and angular (theta, roll, pitch, yaw)
BASE_ACCELERATION = (1.0, 2.0)  # [m/s^2, rad/s^2] linear and angular


@dataclass(frozen=True)
class TeamMember:
    """One robot of a team."""

    model: str  # a .urdf/.xacro path, an example-robot-data name, or a shipped model such as "youbot"
    prefix: str = ""  # put before every link, joint and material name of the member
    pose: tuple[float, float, float] = (0.0, 0.0, 0.0)  # x [m], y [m], theta [rad] of its root in the world
    base: str = "fixed"  # "fixed" keeps the model's root; "planar" or "floating" adds a mobile root joint
    xacro_args: Mapping[str, str] = field(default_factory=dict)  # xacro arguments of the member's file
    package_dirs: Sequence[str] = ()  # folders for its package:// URIs
    base_velocity: tuple[float, float] = BASE_VELOCITY  # [m/s, rad/s] a mobile base's speed limits, for timing
    base_acceleration: tuple[float, float] = BASE_ACCELERATION  # [m/s^2, rad/s^2] its acceleration limits

    def __post_init__(self):
        if self.base not in BASES:
            raise ModelError(
                f"team member '{self.prefix or self.model}': base must be one of {', '.join(BASES)}, got {self.base!r}"
            )
        pose = tuple(float(v) for v in self.pose)
        if len(pose) != 3 or not np.all(np.isfinite(pose)):
            raise ModelError(
                f"team member '{self.prefix or self.model}': pose must be 3 finite numbers [x, y, theta], got {self.pose!r}"
            )
        object.__setattr__(self, "pose", pose)
        for name in ("base_velocity", "base_acceleration"):
            limits = tuple(float(v) for v in getattr(self, name))
            if len(limits) != 2 or not all(np.isfinite(v) and v > 0 for v in limits):
                raise ModelError(
                    f"team member '{self.prefix or self.model}': {name} must be 2 positive numbers "
                    f"[linear, angular], got {getattr(self, name)!r}"
                )
            object.__setattr__(self, name, limits)
        if self.base == "fixed" and (self.base_velocity, self.base_acceleration) != (BASE_VELOCITY, BASE_ACCELERATION):
            raise ModelError(
                f"team member '{self.prefix or self.model}': base_velocity and base_acceleration limit the mobile "
                "base that base: planar or floating adds; this member's base is fixed"
            )

    def to_dict(self) -> dict:
        """The member as plain data (for saved runs).

        The base limits are left out when they are the defaults, so a run saved before they
        existed has the same model record (and resumes).
        """
        data = asdict(self)
        data["pose"], data["xacro_args"], data["package_dirs"] = (
            list(self.pose),
            dict(self.xacro_args),
            list(self.package_dirs),
        )
        for name, default in (("base_velocity", BASE_VELOCITY), ("base_acceleration", BASE_ACCELERATION)):
            if getattr(self, name) == default:
                del data[name]
            else:
                data[name] = list(data[name])
        return data


# elements that only name links and joints of their own model, or that IK and display never read
_DROPPED = ("gazebo", "transmission", "ros2_control")


def _prefixed(root: ET.Element, prefix: str, origin: str) -> tuple[list[ET.Element], str]:
    """The member's link, joint and material elements with prefixed names, and its root link."""
    rename = lambda name: prefix + name  # noqa: E731
    links = [e for e in root if e.tag == "link"]
    joints = [e for e in root if e.tag == "joint"]
    children = {j.find("child").get("link") for j in joints if j.find("child") is not None}  # type: ignore[union-attr]  # the filter keeps joints with a child
    roots = [link.get("name") for link in links if link.get("name") not in children]
    if len(roots) != 1:
        raise ModelError(f"{origin}: a team member needs exactly one root link, found {roots or 'none'}")
    kept = []
    for element in root:
        if element.tag in _DROPPED or not isinstance(element.tag, str):
            continue
        element = _copy(element)
        if element.tag in ("link", "joint", "material"):
            element.set("name", rename(element.get("name")))
        for tag in ("parent", "child"):
            for ref in element.iter(tag):
                ref.set("link", rename(ref.get("link")))
        for mimic in element.iter("mimic"):
            mimic.set("joint", rename(mimic.get("joint")))
        for material in element.iter("material"):
            if material is not element and material.get("name"):
                material.set("name", rename(material.get("name")))
        kept.append(element)
    return kept, rename(roots[0])


def _copy(element: ET.Element) -> ET.Element:
    return ET.fromstring(ET.tostring(element))


def compose_team(members: Sequence[TeamMember]) -> ModelSource:
    """One :class:`~coopik.model.robot.ModelSource` holding every member, placed in one world.

    Raises:
        ModelError: a member's model cannot be loaded, two members' names collide (give them
            distinct prefixes), or a member has no single root link.
    """
    from coopik.model.description import ModelSource, load_model_source

    if not members:
        raise ModelError("a team needs at least one member")
    team = ET.Element("robot", {"name": "team"})
    ET.SubElement(team, "link", {"name": "world"})
    names: dict[str, str] = {}
    package_dirs: list[str] = []
    origins = []
    for member in members:
        source = load_model_source(member.model, member.xacro_args, member.package_dirs)
        origins.append(source.origin)
        package_dirs += [d for d in source.package_dirs if d not in package_dirs]
        try:
            root = ET.fromstring(source.xml)
        except ET.ParseError as err:
            raise ModelError(f"{source.origin}: not valid XML: {err}") from None
        elements, root_link = _prefixed(root, member.prefix, source.origin)
        for element in elements:
            if element.tag in ("link", "joint"):
                key = f"{element.tag} {element.get('name')}"
                if key in names:
                    raise ModelError(
                        f"team members {names[key]} and {member.prefix or member.model} both have a {key}; "
                        "give them distinct prefixes"
                    )
                names[key] = member.prefix or member.model
            team.append(element)
        x, y, theta = member.pose
        joint_name = f"{member.prefix}{'base' if member.base != 'fixed' else 'mount'}"
        if f"joint {joint_name}" in names:
            raise ModelError(
                f"team member {member.prefix or member.model}: its model already has a joint '{joint_name}'"
            )
        joint = ET.SubElement(team, "joint", {"name": joint_name, "type": member.base})
        ET.SubElement(joint, "parent", {"link": "world"})
        ET.SubElement(joint, "child", {"link": root_link})
        ET.SubElement(joint, "origin", {"xyz": f"{x!r} {y!r} 0", "rpy": f"0 0 {theta!r}"})
        if member.base == "planar":
            ET.SubElement(joint, "axis", {"xyz": "0 0 1"})
    xml = ET.tostring(team, encoding="unicode")
    return ModelSource(
        xml, "team(" + ", ".join(f"{m.prefix}{Path(o).name}" for m, o in zip(members, origins)) + ")", package_dirs
    )
