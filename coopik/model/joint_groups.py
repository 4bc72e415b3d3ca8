"""The decision variables grouped per robot and per part (base, arm), from the model's tree.

A cooperative model holds several robots. :func:`joint_groups` finds them from the model
itself: one robot per team member when the robot is a team (:mod:`coopik.model.team`, the members'
name prefixes), otherwise one robot per subtree hanging from the model's root. A robot's base is
the leading run of joints from the root of its chain that move it on the floor or in space:
translations (prismatic joints, or one planar or floating joint, which brings its own rotation),
closed by at most one revolute joint free to turn a whole revolution (unbounded, or bounds at
least 2π apart) when the translations had no rotation. A rotation first is no base: a fixed
arm whose first joint turns freely is all arm, and so are the freely turning joints of an arm on
a planar base. The rest of the robot is its arm, one group per branch (a dual-arm torso has two).

:func:`joint_groups_from_names` is the fallback for results whose robot cannot be rebuilt: it
finds repeated name prefixes and cannot tell a prismatic joint from a revolute one, so only a
planar or floating base (its variables are named ``joint:x``, ``joint:y``, ...) is recognised.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

__all__ = ["JointGroup", "joint_groups", "joint_groups_from_names", "team_prefixes", "by_robot"]

_SEPARATORS = "_:-./"
# joints that move a base on the floor or in space, translation and rotation at once
_MOBILE = ("JointModelPlanar", "JointModelFreeFlyer")
_GREEK = {"theta": "θ", "phi": "φ", "psi": "ψ"}
_FULL_TURN = 2 * math.pi - 1e-9  # [rad] a revolute joint with this range can face any way


@dataclass(frozen=True)
class JointGroup:
    """Decision variables of one robot that belong together in a plot: its base, or one arm."""

    robot: str  # the robot's label, e.g. "MM1" (its name prefix in upper case) or "robot"
    prefix: str  # the name prefix the robot's variables share, e.g. "mm1_" ("" if none)
    part: str  # "base", "arm", or "joints" (joint types unknown: grouped from names only)
    name: str  # the group's name: the part, or an arm's own name when the robot has several
    indices: tuple[int, ...]  # the group's columns of the decision vector x
    labels: tuple[str, ...]  # short names of those variables (the prefixes they share dropped)
    unit: str = ""  # "m", "rad" or "m, rad": the units of the group's variables ("" if unknown)
    floor: tuple[int, int] | None = None  # columns of x with the base's x and y [m], if it has both

    @property
    def title(self) -> str:
        """The group's name with its units, e.g. ``"base [m, rad]"``."""
        return f"{self.name} [{self.unit}]" if self.unit else self.name

    @property
    def key(self) -> str:
        """The robot's prefix without separators, for file names (``""`` if it has none)."""
        return self.prefix.strip(_SEPARATORS)


def by_robot(groups: Sequence[JointGroup]) -> list[list[JointGroup]]:
    """The groups per robot, robots and their groups in the order given."""
    robots: dict[tuple[str, str], list[JointGroup]] = {}
    for group in groups:
        robots.setdefault((group.robot, group.prefix), []).append(group)
    return list(robots.values())


def team_prefixes(spec: Mapping[str, Any] | None) -> list[str] | None:
    """The members' name prefixes of a robot's :attr:`~coopik.model.robot.CooperativeRobot.spec`, None if not a team."""
    members = spec.get("team") if isinstance(spec, Mapping) else None
    if not members:
        return None
    return [str(m.get("prefix", "") if isinstance(m, Mapping) else getattr(m, "prefix", "")) for m in members]


@dataclass(frozen=True)
class _Joint:
    """A joint of the reduced model that holds decision variables."""

    id: int  # Pinocchio joint index
    parent: int  # Pinocchio index of its parent joint (0: the root)
    columns: tuple[int, ...]  # its columns of x
    motion: str  # "slide" (prismatic, translation), "mobile" (planar, floating), "turn" (a free revolute), ""
    axis: str  # "xy" for a planar or floating joint, "x" or "y" for a prismatic joint along it, else ""


def _joints(robot: Any) -> list[_Joint]:
    """The joints of ``robot.model`` with decision variables (mimic followers have none), in model order."""
    model = robot.model
    lower, upper = robot.bounds
    mimic = getattr(robot, "mimic", None) or {}
    joints, ix = [], 0
    for j in range(1, model.njoints):
        if model.names[j] in mimic:
            continue  # computed from its leader
        kind = model.joints[j].shortname()
        columns = tuple(range(ix, ix + model.joints[j].nv))
        ix += len(columns)
        parent = int(model.parents[j])
        while parent > 0 and model.names[parent] in mimic:  # a follower between: its leader's place
            parent = int(model.parents[parent])
        prismatic = (kind.startswith("JointModelP") and kind != "JointModelPlanar") or kind == "JointModelTranslation"
        revolute = kind.startswith("JointModelR") and len(columns) == 1
        # not "< a full turn" rather than ">=": unbounded (inf - -inf) and nan ranges turn freely
        turns = revolute and not (upper[columns[0]] - lower[columns[0]] < _FULL_TURN)
        motion = "mobile" if kind in _MOBILE else "slide" if prismatic else "turn" if turns else ""
        axis = {"JointModelPX": "x", "JointModelPY": "y", "JointModelTranslation": "xy"}.get(kind, "")
        axis = "xy" if kind in _MOBILE else axis
        joints.append(_Joint(j, parent, columns, motion, axis))
    return joints


def _floor(base: Sequence[_Joint]) -> tuple[int, int] | None:
    """The base's x and y columns: of its planar or floating joint, or of its prismatic joints along x and y."""
    along: dict[str, int] = {}
    for joint in base:
        if joint.axis == "xy":
            return joint.columns[0], joint.columns[1]
        if joint.axis:
            along.setdefault(joint.axis, joint.columns[0])
    return (along["x"], along["y"]) if len(along) == 2 else None


def _root(joint: int, parents: Mapping[int, int], inside: set[int]) -> int:
    """The topmost ancestor of ``joint`` (itself included) reached through joints in ``inside``."""
    while parents[joint] in inside:
        joint = parents[joint]
    return joint


def _base(members: Sequence[_Joint], inside: set[int]) -> dict[int, _Joint]:
    """The leading run of ``members`` (model order) that moves the robot: translations, then one free turn."""
    base: dict[int, _Joint] = {}
    translated = rotated = False
    for joint in members:  # model order: a parent before its children
        if rotated or (joint.parent in inside and joint.parent not in base):
            continue  # the base is closed, or the joint is not on its run
        if joint.motion in ("slide", "mobile"):
            translated, rotated = True, joint.motion == "mobile"
        elif joint.motion == "turn" and translated:
            rotated = True
        else:
            continue
        base[joint.id] = joint
    return base


def joint_groups(robot: Any) -> list[JointGroup]:
    """The decision variables of ``robot`` grouped per robot of the model, base first, then its arms.

    Args:
        robot: a :class:`~coopik.model.robot.CooperativeRobot` (its reduced Pinocchio ``model``,
            ``joint_names``, ``bounds``, ``angular`` and, for a team, ``spec``).

    Returns:
        Per robot (team members in the team's order, otherwise the root's subtrees in model
        order), its base group if it has a base, then one arm group per branch of the rest.
    """
    joints = _joints(robot)
    names = list(robot.joint_names)
    angular = getattr(robot, "angular", None)
    parents = {j.id: j.parent for j in joints}
    prefixes = team_prefixes(getattr(robot, "spec", None))
    if prefixes is not None:
        members: list[Any] = _by_prefix([robot.model.names[j.id] for j in joints], prefixes)
        robots = [(prefix, [joints[i] for i in idx]) for prefix, idx in members]
    else:
        subtrees: dict[int, list[_Joint]] = {}
        for joint in joints:
            subtrees.setdefault(_root(joint.id, parents, set(parents)), []).append(joint)
        robots = [(_common_prefix([names[c] for j in js for c in j.columns]), js) for js in subtrees.values()]
    groups = []
    for i, (prefix, members) in enumerate(robots):
        label = _robot_label(prefix, i, len(robots))
        inside = {j.id for j in members}
        base = _base(members, inside)
        if base:
            columns = [c for j in base.values() for c in j.columns]
            groups.append(_group(label, prefix, "base", "base", columns, names, angular, _floor(list(base.values()))))
        rest = {j.id: j for j in members if j.id not in base}
        branches: dict[int, list[int]] = {}
        for joint in rest.values():
            branches.setdefault(_root(joint.id, parents, set(rest)), []).extend(joint.columns)
        arms = list(branches.values())
        for a, columns in enumerate(arms):
            name = "arm" if len(arms) == 1 else _branch_name([names[c][len(prefix) :] for c in columns], a)
            groups.append(_group(label, prefix, "arm", name, columns, names, angular))
    return groups


def joint_groups_from_names(joint_names: Sequence[str], prefixes: Sequence[str] | None = None) -> list[JointGroup]:
    """Groups from the variables' names alone, for a result whose robot cannot be rebuilt.

    Args:
        joint_names: the decision variables' names, in x's order.
        prefixes: the team members' name prefixes (:func:`team_prefixes`), if known.

    Returns:
        Per robot (by ``prefixes``, or by a first name part repeated with the same remaining
        names, e.g. ``mm1_``/``mm2_``; otherwise one robot), a base group when the robot starts
        with a planar or floating joint's ``joint:x``, ``joint:y`` variables, then its other
        variables as an arm (or, with no base found, as ``"joints"`` of unknown units).
    """
    names = list(joint_names)
    robots = _by_prefix(names, prefixes) if prefixes is not None else _repeated(names)
    groups = []
    for i, (prefix, idx) in enumerate(robots):
        label = _robot_label(prefix, i, len(robots))
        joint = names[idx[0]].rpartition(":")[0] if ":" in names[idx[0]] else None
        base = [c for c in idx if joint and names[c].startswith(joint + ":")]
        coords = {names[c].rpartition(":")[2]: c for c in base}
        if "x" in coords and "y" in coords:
            groups.append(_group(label, prefix, "base", "base", base, names, None, (coords["x"], coords["y"])))
            rest = [c for c in idx if c not in base]
            if rest:
                groups.append(_group(label, prefix, "arm", "arm", rest, names, None))
        else:
            groups.append(_group(label, prefix, "joints", "joints", idx, names, None))
    return groups


def _group(
    robot: str,
    prefix: str,
    part: str,
    name: str,
    columns: Sequence[int],
    names: Sequence[str],
    angular: Sequence[bool] | None,
    floor: tuple[int, int] | None = None,
) -> JointGroup:
    kinds = {bool(angular[c]) for c in columns} if angular is not None else set()
    unit = "" if not kinds else "m, rad" if len(kinds) == 2 else "rad" if True in kinds else "m"
    labels = _short_labels([names[c][len(prefix) :] if names[c].startswith(prefix) else names[c] for c in columns])
    return JointGroup(robot, prefix, part, name, tuple(columns), tuple(labels), unit, floor)


def _by_prefix(names: Sequence[str], prefixes: Sequence[str]) -> list[tuple[str, list[int]]]:
    """``(prefix, indices)`` per prefix, in the prefixes' order; a name takes its longest matching prefix."""
    longest = sorted(set(prefixes), key=len, reverse=True)
    members: dict[str, list[int]] = {p: [] for p in prefixes}
    for i, name in enumerate(names):
        members.setdefault(next((p for p in longest if name.startswith(p)), ""), []).append(i)
    return [(p, idx) for p, idx in members.items() if idx]


def _repeated(names: Sequence[str]) -> list[tuple[str, list[int]]]:
    """Robots by a first name part that repeats with the same remaining names, else one robot."""
    heads: dict[str, list[int]] = {}
    for i, name in enumerate(names):
        cut = min((name.find(s) for s in _SEPARATORS if s in name), default=-1)
        if cut < 0:
            heads = {}
            break
        heads.setdefault(name[: cut + 1], []).append(i)
    tails = {tuple(names[i][len(h) :] for i in idx) for h, idx in heads.items()}
    if len(heads) >= 2 and len(tails) == 1:
        return list(heads.items())
    return [(_common_prefix(names), list(range(len(names))))] if names else []


def _common_prefix(names: Sequence[str]) -> str:
    """The longest prefix of all ``names`` that ends at a separator (``""`` for fewer than two names)."""
    if len(names) < 2:
        return ""
    common = os.path.commonprefix(list(names))
    cut = max(common.rfind(s) for s in _SEPARATORS)
    return common[: cut + 1]


def _short_labels(names: Sequence[str]) -> list[str]:
    """``names`` without the prefix and suffix they all share (at separators); bare numbers become ``qN``."""
    labels = list(names)
    if len(labels) > 1:
        head = len(_common_prefix(labels))
        tail = len(_common_prefix([n[::-1] for n in labels]))
        cut = [n[head : len(n) - tail] for n in labels]
        if all(cut) and len(set(cut)) == len(cut):
            labels = cut
    return [f"q{n}" if n.isdigit() else _GREEK.get(n, n) for n in labels]


def _branch_name(names: Sequence[str], i: int) -> str:
    """An arm's name: the prefix its variables share (``arm_left``), else ``arm N``."""
    return _common_prefix(names).strip(_SEPARATORS) or f"arm {i + 1}"


def _robot_label(prefix: str, i: int, n: int) -> str:
    stripped = prefix.strip(_SEPARATORS)
    if stripped:
        return stripped.upper()
    return "robot" if n == 1 else f"robot {i + 1}"
