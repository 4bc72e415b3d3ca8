"""A task file's ``task.timing``: its joint names checked against the robot, resolved to :func:`coopik.retime`'s options.

The schema (:class:`coopik.task.schema.TimingSpec`) checks the numbers at load; the names of
``velocity`` and ``acceleration`` can only be checked once the robot is built, and
:func:`timing_problems` names the entry at fault.
"""

from __future__ import annotations

from typing import Any

from coopik.motion.limits import DEFAULT_KEY
from coopik.task.errors import Loc

__all__ = ["timing_problems", "timing_options"]


def timing_problems(task, robot) -> list[tuple[Loc, str]]:
    """``(location, message)`` of each name in ``task.timing`` that is not one of ``robot``'s decision variables."""
    spec = task.task.timing
    if spec is None:
        return []
    names = list(robot.joint_names)
    problems: list[tuple[Loc, str]] = []
    for key, given, allowed in (("velocity", spec.velocity, ()), ("acceleration", spec.acceleration, (DEFAULT_KEY,))):
        for name in given:
            if name not in names and name not in allowed:
                extra = f" (or '{DEFAULT_KEY}' for the others)" if allowed else ""
                problems.append(
                    (
                        ("task", "timing", key, name),
                        f"unknown joint {name!r}{extra}; robot.joint_names are: {', '.join(names)}",
                    )
                )
    return problems


def timing_options(task) -> dict[str, Any] | None:
    """``task.timing`` as the keyword arguments of :func:`coopik.retime`, or None for an untimed task."""
    spec = task.task.timing
    if spec is None:
        return None
    return {
        "object_speed": spec.object_speed,
        "acceleration": dict(spec.acceleration),
        "velocity": dict(spec.velocity),
        "rate": spec.rate,
    }
