"""Joint-motion panels: which groups a result's joints fall in, and the lines of one group.

A result knows its joints' names; its robot (kept by a fresh run, rebuilt from the model it
records when loaded) tells which of them are a robot's base and which its arm
(:func:`coopik.model.joint_groups.joint_groups`). A result whose robot cannot be rebuilt is grouped
from the names alone (:func:`coopik.model.joint_groups.joint_groups_from_names`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from coopik.exceptions import CoopikError
from coopik.model.joint_groups import JointGroup, joint_groups, joint_groups_from_names, team_prefixes

__all__ = ["groups_of", "draw_joints"]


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
    names = list(result.joint_names)
    robot = _robot_of(result)
    if robot is not None and list(robot.joint_names) == names:
        return joint_groups(robot)
    return joint_groups_from_names(names, team_prefixes(getattr(result, "model", None)))


def _robot_of(result: Any) -> Any:
    robot = getattr(result, "robot", None)
    if not callable(robot):
        return None
    try:
        return robot()
    except CoopikError:  # no model recorded, or its files are gone: group by the names
        return None


def draw_joints(
    ax: Any, x: np.ndarray, group: JointGroup, *, alpha: float = 1.0, linewidth: float = 1.2, label: bool = True
) -> None:
    """Each variable of ``group`` vs the point k = 1..K, one colour of the cycle each.

    Args:
        ax: the axes to draw on.
        x: (K, D) configurations.
        group: the variables to draw.
        alpha: line opacity.
        linewidth: line width.
        label: give each line its variable's short label (for a legend).
    """
    k = np.arange(1, x.shape[0] + 1)
    for c, (j, name) in enumerate(zip(group.indices, group.labels)):
        ax.plot(k, x[:, j], color=f"C{c}", alpha=alpha, linewidth=linewidth, label=name if label else None)
