"""Which pairs of collision objects are checked, and SRDF ``<disable_collisions>`` entries.

Every pair of objects on different joints is checked, except:

- objects on the same joint: they are rigidly attached (links joined by fixed joints included);
- adjacent objects: on a joint and on its nearest ancestor joint that carries geometry (joints
  whose links have none, such as the x and y joints of a planar base, are looked through), as
  their links touch at the joint by construction. A one-degree-of-freedom joint mounted on the
  world (a fixed arm's first joint, Baxter's shoulders on its torso) is adjacent to the nearest
  world link with geometry it is bolted to (through fixed joints); a base that drives is not.
  Other geometry fixed in the world (the world's links, the links of locked joints, obstacles)
  is checked against everything that moves (disable a pair by name);
- disabled link pairs: given as ``(link_a, link_b)`` names, or read from an SRDF file's
  ``<disable_collisions link1="..." link2="..."/>`` entries (the MoveIt convention), for links
  that overlap in every configuration or can never meet.

A pair is labelled by the robots its objects belong to (one subtree of the model's root each,
:func:`~coopik.model.collision.geometry.robot_roots`): ``"within"`` one robot (self-collision),
``"between"`` two robots, or ``"world"`` when one object is fixed in the world.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import pinocchio as pin

from coopik.exceptions import FrameNotFound, InputError
from coopik.model.collision.geometry import CollisionObject

__all__ = [
    "WITHIN",
    "BETWEEN",
    "WORLD",
    "OBJECT",
    "CollisionPair",
    "collision_pairs",
    "adjacent_joints",
    "world_adjacent",
    "parse_srdf",
    "read_srdf",
]

WITHIN = "within"  # both objects on one robot: self-collision
BETWEEN = "between"  # objects of two robots
WORLD = "world"  # one object fixed in the world (a world link, an obstacle)
OBJECT = "object"  # the carried object and a link or an obstacle


@dataclass(frozen=True)
class CollisionPair:
    """Two collision objects whose distance is checked."""

    first: int  # index of the first object (the lower one) in the GeometryModel
    second: int  # index of the second object
    links: tuple[str, str]  # their links' names
    kind: str  # WITHIN, BETWEEN, WORLD or OBJECT

    @property
    def name(self) -> str:
        """``"link_a / link_b"``."""
        return f"{self.links[0]} / {self.links[1]}"


def parse_srdf(text: str, origin: str = "SRDF") -> list[tuple[str, str]]:
    """The ``(link1, link2)`` of every ``<disable_collisions>`` element of an SRDF document.

    Raises:
        InputError: XML that does not parse, or an entry without ``link1`` or ``link2``.
    """
    try:
        root = ET.fromstring(text)
    except ET.ParseError as err:
        raise InputError(f"{origin}: not valid XML: {err}", name=origin) from None
    pairs = []
    for entry in root.iter("disable_collisions"):
        first, second = entry.get("link1"), entry.get("link2")
        if not first or not second:
            raise InputError(
                f"{origin}: <disable_collisions> needs both link1 and link2, got {dict(entry.attrib)}", name=origin
            )
        pairs.append((first, second))
    return pairs


def read_srdf(path: str | Path) -> list[tuple[str, str]]:
    """The disabled link pairs of the SRDF file ``path`` (see :func:`parse_srdf`).

    Raises:
        InputError: a file that cannot be read or parsed.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as err:
        raise InputError(f"{path}: cannot read the SRDF file: {err.strerror or err}", name=str(path)) from None
    return parse_srdf(text, str(path))


def adjacent_joints(model: pin.Model, joints: Iterable[int]) -> set[frozenset[int]]:
    """Pairs of joints of ``model`` that are adjacent, among the ``joints`` that carry geometry.

    Each moving joint is paired with its nearest ancestor in ``joints`` other than the universe;
    the joints in between carry none.
    """
    carrying = set(int(j) for j in joints)
    adjacent = set()
    for j in carrying:
        if j == 0:
            continue
        p = model.parents[j]
        while p != 0 and p not in carrying:
            p = model.parents[p]
        if p != 0:
            adjacent.add(frozenset((j, p)))
    return adjacent


def world_adjacent(model: pin.Model, objects: Sequence[CollisionObject]) -> set[tuple[int, str]]:
    """``(joint, link)``: a joint mounted on the world, and the world link with geometry it is bolted to.

    A one-degree-of-freedom joint with geometry whose parent is the world (a fixed arm's first
    joint) is adjacent to the nearest world link with geometry below it, through fixed joints.
    A base that drives (x and y joints without geometry, a planar joint, a free flyer) is not:
    it can go anywhere. ``objects`` are the robot's own (no obstacle is a mount).
    """
    world_links = {o.link for o in objects if o.joint == 0}
    out = set()
    for j in {o.joint for o in objects}:
        if j == 0 or model.parents[j] != 0 or model.joints[j].nv != 1:
            continue
        frame = model.frames[model.getFrameId(model.names[j], pin.FrameType.JOINT)].parentFrame
        while True:  # the body the joint is bolted to, then down the fixed joints to the root
            f = model.frames[frame]
            if f.type == pin.FrameType.BODY and f.name in world_links:
                out.add((j, f.name))
                break
            if frame == 0 or f.parentFrame == frame:
                break
            frame = f.parentFrame
    return out


def _disabled_links(model: pin.Model, disabled: Iterable[Sequence[str]]) -> set[frozenset[str]]:
    links = [f.name for f in model.frames if f.type == pin.FrameType.BODY]
    known = set(links)
    out = set()
    for entry in disabled:
        if len(entry) != 2:
            raise InputError(f"a disabled pair needs two link names, got {tuple(entry)}", name="disabled")
        for name in entry:
            if name not in known:
                raise FrameNotFound(f"disabled collision pair names the unknown link '{name}'", name=name, frames=links)
        out.add(frozenset(entry))
    return out


def collision_pairs(
    model: pin.Model,
    objects: Sequence[CollisionObject],
    disabled: Iterable[Sequence[str]] = (),
    srdf: str | Path | None = None,
    links: int | None = None,
) -> list[CollisionPair]:
    """The pairs of ``objects`` to check (see the module's rules), in GeometryModel order.

    Args:
        model: the model the objects' joints belong to.
        objects: from :func:`~coopik.model.collision.geometry.collision_objects`.
        disabled: ``(link_a, link_b)`` pairs never checked.
        srdf: an SRDF file whose ``<disable_collisions>`` entries are added to ``disabled``.
        links: how many of ``objects``, first, are the robot's own geometry (None: all); the
            rest (obstacles) are never a joint's mount.

    Raises:
        FrameNotFound: a disabled pair names a link the model does not have.
        InputError: an SRDF file that cannot be read or parsed, or a malformed entry.
    """
    entries = list(disabled) + (read_srdf(srdf) if srdf is not None else [])
    off = _disabled_links(model, entries)
    adjacent = adjacent_joints(model, (o.joint for o in objects))
    bolted = world_adjacent(model, objects[:links] if links is not None else objects)
    pairs = []
    for i, a in enumerate(objects):
        for b in objects[i + 1 :]:
            if a.joint == b.joint or frozenset((a.joint, b.joint)) in adjacent:
                continue
            if (a.joint, b.link) in bolted or (b.joint, a.link) in bolted:
                continue
            if frozenset((a.link, b.link)) in off:
                continue
            if a.robot == 0 or b.robot == 0:
                kind = WORLD
            else:
                kind = WITHIN if a.robot == b.robot else BETWEEN
            pairs.append(CollisionPair(a.index, b.index, (a.link, b.link), kind))
    return pairs
