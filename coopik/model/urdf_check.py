"""Checks of URDF text before Pinocchio parses it: XML, links, joints, their links and limits.

Pinocchio's parser (urdfdom) says little about what it refuses and prints it on stderr, so a
description is checked here first, with the standard library's XML parser and no mesh
library: a strict parse (a truncated file is refused), the ``<robot>`` root, the required
attributes of links, joints, limits and geometry, the numbers of origins, axes and limits,
and the links each joint names. The problems' wording is the URDF spec's (and yourdfpy's, which
coopik used before). What was learnt of a text is cached, so a model loaded again (a study's
jobs, a resumed run) is not parsed again.

The URDF spec makes ``lower``/``upper`` of a ``<limit>`` optional (urdfdom and Pinocchio read
them as 0): a joint without them is fine off the chains to the end-effectors, where it is
locked (a warning names it), and a :class:`~coopik.exceptions.BoundsError` on a chain unless
bounds are given for it.
"""

from __future__ import annotations

import functools
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from xml.etree import ElementTree

from coopik.exceptions import BoundsError, ModelError

__all__ = ["check_urdf", "urdf_facts", "end_effector_chains", "UrdfFacts", "JOINT_TYPES"]

JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")
SHAPES = ("sphere", "cylinder", "box", "mesh")
_SHAPE_ATTRIBUTES = {"sphere": ("radius",), "cylinder": ("radius", "length"), "box": ("size",), "mesh": ()}
_LIMIT_NUMBERS = ("lower", "upper", "effort", "velocity")
_OPTIONAL_LIMITS = ("upper", "lower")  # checked in this order, so messages list them so


@dataclass(frozen=True)
class UrdfFacts:
    """What the checks learnt of one URDF text."""

    problems: tuple[str, ...]  # each problem, "joint 'name': what", in document order
    joints: tuple[tuple[str, str, str], ...]  # (name, parent link, child link) of every joint
    links: frozenset[str]  # the link names
    unlimited: tuple[tuple[str, tuple[str, ...]], ...]  # (joint, the optional limits it lacks)


def _missing(value: str | None) -> bool:
    return value is None or value == ""


def _numbers(element: ElementTree.Element | None, attribute: str, count: int | None) -> list[str]:
    """Why ``attribute`` of ``element`` is not ``count`` numbers (any count when None).

    [] when it is, or when the element or the attribute is absent.
    """
    value = None if element is None else element.get(attribute)
    if element is None or value is None:
        return []
    # yourdfpy, coopik's earlier validator, accepted commas between the numbers of these two
    parts = value.replace(",", " ").split() if element.tag in ("box", "mesh") else value.split()
    try:
        [float(p) for p in parts]
    except ValueError:
        return [f"<{element.tag}> attribute '{attribute}' is not a number: {value!r}"]
    if count is not None and len(parts) != count:
        return [f"<{element.tag}> attribute '{attribute}' must be {count} number(s), got {value!r}"]
    return []


def _origin_problems(element: ElementTree.Element) -> list[str]:
    origin = element.find("origin")
    return _numbers(origin, "xyz", 3) + _numbers(origin, "rpy", 3)


def _geometry_problems(owner: ElementTree.Element) -> list[str]:
    """The problems of one ``<visual>`` or ``<collision>``."""
    problems = _origin_problems(owner)
    geometry = owner.find("geometry")
    if geometry is None:
        return problems + ["<geometry> is missing."]
    shapes = [child for child in geometry if child.tag in SHAPES]
    if len(geometry) and geometry[0].tag not in SHAPES:
        return problems + [f"<geometry> holds <{geometry[0].tag}>, which is none of <{'>, <'.join(SHAPES)}>."]
    if not shapes:
        return problems + ["One of <sphere>, <cylinder>, <box>, <mesh> needs to be defined as a child of <geometry>."]
    shape = shapes[0]
    for attribute in _SHAPE_ATTRIBUTES[shape.tag]:
        if shape.get(attribute) is None:
            problems.append(f"<{shape.tag}> is missing attribute '{attribute}'.")
        else:
            problems += _numbers(shape, attribute, 3 if attribute == "size" else 1)
    if shape.tag == "mesh":
        problems += _numbers(shape, "scale", None)
    return problems


def _link_problems(link: ElementTree.Element) -> list[str]:
    problems = ["The <link> tag misses a 'name' attribute."] if _missing(link.get("name")) else []
    inertial = link.find("inertial")
    if inertial is not None:
        problems += _origin_problems(inertial)
        problems += _numbers(inertial.find("mass"), "value", 1)
        for attribute in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
            problems += _numbers(inertial.find("inertia"), attribute, 1)
    for tag in ("visual", "collision"):
        for element in link.findall(tag):
            problems += _geometry_problems(element)
    return problems


def _joint_problems(joint: ElementTree.Element) -> tuple[list[str], list[str]]:
    """The problems of a joint, and the optional limits its ``<limit>`` lacks."""
    problems = ["The <joint> tag misses a 'name' attribute."] if _missing(joint.get("name")) else []
    kind = joint.get("type")
    if _missing(kind) or kind not in JOINT_TYPES:
        problems.append(
            "The <joint> tag misses a 'type' attribute or value is not part of allowed values "
            f"[{', '.join(JOINT_TYPES)}]."
        )
    for role in ("parent", "child"):
        tag = joint.find(role)
        if tag is None or _missing(tag.get("link")):
            problems.append(f"The <{role}> of a <joint> is missing.")
    problems += _origin_problems(joint)
    problems += _numbers(joint.find("axis"), "xyz", 3)
    limit, lacks = joint.find("limit"), []
    if kind in ("revolute", "prismatic"):
        if limit is None:
            problems.append("The <limit> of a (prismatic, revolute) joint is missing.")
        else:
            lacks = [name for name in _OPTIONAL_LIMITS if _missing(limit.get(name))]
    if limit is not None:
        for name in ("effort", "velocity"):
            if _missing(limit.get(name)):
                problems.append(f"Tag <limit> of joint is missing attribute '{name}'.")
        for name in _LIMIT_NUMBERS:
            problems += _numbers(limit, name, 1) if limit.get(name) else []
    for name in ("multiplier", "offset"):
        problems += _numbers(joint.find("mimic"), name, 1)
    return problems, lacks


def _where(kind: str, element: ElementTree.Element, message: str) -> str:
    message = message.rstrip(".")
    name = element.get("name")
    return f"{kind} '{name}': {message}" if name else message


@functools.lru_cache(maxsize=32)
def urdf_facts(xml: str) -> UrdfFacts | str:
    """Parse and check ``xml`` (cached per text).

    Returns:
        What was learnt, or why the text is no URDF at all (not well-formed XML, or its root
        is not ``<robot>``) as a string.
    """
    try:
        root = ElementTree.fromstring(xml.encode("utf-8"))  # bytes: a text may declare its encoding
    except ElementTree.ParseError as err:
        return f"not well-formed XML: {err}"
    if root.tag != "robot":
        return f"not a URDF: the root element is <{root.tag}>, not <robot>"
    problems = ["The <robot> tag misses a 'name' attribute"] if _missing(root.get("name")) else []
    links = root.findall("link")
    for link in links:
        problems += [_where("link", link, m) for m in _link_problems(link)]
    joints, unlimited = [], []
    for joint in root.findall("joint"):
        found, lacks = _joint_problems(joint)
        problems += [_where("joint", joint, m) for m in found]
        parent, child = joint.find("parent"), joint.find("child")
        joints.append(
            (
                str(joint.get("name")),
                "" if parent is None else str(parent.get("link")),
                "" if child is None else str(child.get("link")),
            )
        )
        if lacks:
            unlimited.append((str(joint.get("name")), tuple(lacks)))
    for material in root.findall("material"):
        problems += [_where("material", material, m) for m in _numbers(material.find("color"), "rgba", 4)]
    return UrdfFacts(
        tuple(problems), tuple(joints), frozenset(str(link.get("name")) for link in links), tuple(unlimited)
    )


def end_effector_chains(facts: UrdfFacts, frames: Sequence[str]) -> dict[str, str]:
    """``joint name -> end-effector frame`` for the joints from the root to each frame.

    A frame is a link or a joint of the URDF, as in Pinocchio; frames the file lacks are skipped.
    """
    by_child = {child: (name, parent) for name, parent, child in facts.joints}
    child_of = {name: child for name, _, child in facts.joints}
    chains: dict[str, str] = {}
    for frame in frames:
        link = child_of.get(frame, frame)
        seen: set[str] = set()
        while link in by_child and link not in seen:
            seen.add(link)
            name, link = by_child[link]
            chains.setdefault(name, frame)
    return chains


def check_urdf(xml: str, origin: str, end_effectors: Sequence[str] | None = None, bounded: Sequence[str] = ()) -> None:
    """Check a URDF text, naming ``origin`` (its file) in every message.

    Args:
        xml: the URDF text.
        origin: where it came from, for the messages.
        end_effectors: the end-effector frames, if known, to check the joints of their chains.
        bounded: the joints given bounds (a chain joint without limits is fine then).

    Raises:
        ModelError: not well-formed XML, not a URDF, or a URDF with problems (the first five
            are listed), or a joint naming a link that does not exist.
        BoundsError: a joint on an end-effector chain without position limits.
    """
    facts = urdf_facts(xml)
    if isinstance(facts, str):
        raise ModelError(f"{origin}: {facts}")
    if facts.problems:
        listed = "; ".join(facts.problems[:5]) + ("; ..." if len(facts.problems) > 5 else "")
        raise ModelError(f"{origin}: the URDF has {len(facts.problems)} problem(s): {listed}")
    for name, parent, child in facts.joints:
        for role, link in (("parent", parent), ("child", child)):
            if link not in facts.links:
                raise ModelError(f"{origin}: joint '{name}' names {role} link '{link}', which does not exist")
    if not facts.unlimited:
        return
    unlimited = dict(facts.unlimited)
    chains = end_effector_chains(facts, end_effectors or ())
    strict = {name: lacks for name, lacks in unlimited.items() if name in chains and name not in bounded}
    if strict:
        listed = "; ".join(
            f"'{n}' (to '{chains[n]}') lacks {' and '.join(repr(m) for m in lacks)}" for n, lacks in strict.items()
        )
        first = next(iter(strict))
        raise BoundsError(
            f"{origin}: joint(s) on the end-effector chains without position limits: {listed}; "
            f"add them to its <limit>, or give bounds, e.g. bounds={{'{first}': (lower, upper)}}"
        )
    off = [name for name in unlimited if name not in chains]
    if off:
        where = "off the end-effector chains, locked" if end_effectors else "fine off the end-effector chains (locked)"
        warnings.warn(
            f"{origin}: joint(s) {', '.join(off)} have no 'lower'/'upper' position limit "
            f"(optional in URDF, read as 0): {where}",
            UserWarning,
            stacklevel=3,
        )
