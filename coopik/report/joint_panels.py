"""Joint-motion panels: which groups a result's joints fall in, their units, and the lines of one panel.

A result knows its joints' names; its robot (kept by a fresh run, rebuilt from the model it
records when loaded) tells which of them are a robot's base and which its arm
(:func:`coopik.model.joint_groups.joint_groups`), and which are lengths [m] and which angles
[rad]. A result whose robot cannot be rebuilt is grouped from the names alone
(:func:`coopik.model.joint_groups.joint_groups_from_names`). A group that holds both lengths and
angles (a mobile base's x, y and theta) is drawn as two panels, so that every axis has one unit.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from coopik.exceptions import CoopikError
from coopik.model.joint_groups import JointGroup, by_robot, joint_groups, joint_groups_from_names, team_prefixes

__all__ = ["JointPanel", "groups_of", "joint_panels", "draw_joints"]

_LENGTH_COORDINATES = ("x", "y", "z")  # a base joint's variables named joint:x, :y, :z are lengths


@dataclass(frozen=True)
class JointPanel:
    """The variables of one joint group drawn on one axis: all of one unit."""

    group: JointGroup  # the group they belong to
    columns: tuple[int, ...]  # their columns of x
    unit: str  # "m", "rad", or "" when the result does not tell

    @property
    def title(self) -> str:
        """The group's name with the panel's unit, e.g. ``"base [m]"``."""
        return f"{self.group.name} [{self.unit}]" if self.unit else self.group.name


def groups_of(result: Any, groups: Sequence[JointGroup] | None = None) -> list[JointGroup]:
    """The joint groups to plot ``result`` by.

    Args:
        result: a :class:`~coopik.run.result.TrackingResult`, or anything with ``joint_names``
            (and, to group by the model, a ``robot()`` method).
        groups: the groups to use; given, they are returned as they are.

    Returns:
        ``groups``; else those of the result's robot, if it can be had and its variables are
        the result's; else those found from the result's joint names.
    """
    if groups is not None:
        return list(groups)
    robot = _robot_of(result)
    if robot is not None:
        return joint_groups(robot)
    return joint_groups_from_names(list(result.joint_names), team_prefixes(getattr(result, "model", None)))


def joint_panels(result: Any, groups: Sequence[JointGroup] | None = None) -> list[list[JointPanel]]:
    """The panels of ``result``'s joints per robot: one per group, or two (lengths, angles) for a mixed one.

    Args:
        result: as for :func:`groups_of`.
        groups: the joint groups (default: :func:`groups_of`).

    Returns:
        Per robot (as :func:`~coopik.model.joint_groups.by_robot` orders them), its panels.
    """
    robot = _robot_of(result)
    if groups is None:
        groups = joint_groups(robot) if robot is not None else groups_of(result)
    angular = None if robot is None else np.asarray(robot.angular, dtype=bool)
    names = list(result.joint_names)
    robots = []
    for parts in by_robot(groups):
        panels = []
        for group in parts:
            units = [_unit(c, group, names, angular) for c in group.indices]
            for unit in dict.fromkeys(units):
                panels.append(JointPanel(group, tuple(c for c, u in zip(group.indices, units) if u == unit), unit))
        robots.append(panels)
    return robots


def _unit(column: int, group: JointGroup, names: Sequence[str], angular: np.ndarray | None) -> str:
    """The unit of one variable: from the robot if known, else from the group, else from its name."""
    if angular is not None:
        return "rad" if angular[column] else "m"
    if group.unit in ("m", "rad"):
        return group.unit
    if group.part == "base" or group.unit == "m, rad":
        # a base: its x and y on the floor, a joint:z, are lengths; the rest are its angles
        floor = group.floor or ()
        return "m" if column in floor or names[column].rpartition(":")[2] in _LENGTH_COORDINATES else "rad"
    return ""


def _robot_of(result: Any) -> Any:
    """The result's robot, if it can be had and its variables are the result's; else None."""
    robot = getattr(result, "robot", None)
    if not callable(robot):
        return None
    try:
        robot = robot()
    except CoopikError:  # no model recorded, or its files are gone: group by the names
        return None
    return robot if list(robot.joint_names) == list(result.joint_names) else None


def draw_joints(
    ax: Any,
    x: np.ndarray,
    group: JointGroup,
    *,
    alpha: float = 1.0,
    linewidth: float = 1.2,
    label: bool = True,
    columns: Sequence[int] | None = None,
    names: Sequence[str] | None = None,
) -> None:
    """Each variable of ``group`` vs the point k = 0..K-1 (as the CSV files count), one colour each.

    Args:
        ax: the axes to draw on.
        x: (K, D) configurations.
        group: the variables to draw.
        alpha: line opacity.
        linewidth: line width.
        label: give each line a label (for a legend).
        columns: only these of the group's columns (a :class:`JointPanel`'s); default all.
        names: every variable's name (the result's ``joint_names``) to label the lines with;
            default the group's short labels.
    """
    k = np.arange(x.shape[0])
    short = dict(zip(group.indices, group.labels))
    for c, j in enumerate(group.indices if columns is None else columns):
        name = short[j] if names is None else names[j]
        ax.plot(k, x[:, j], color=f"C{c}", alpha=alpha, linewidth=linewidth, label=name if label else None)
