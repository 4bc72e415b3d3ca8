"""``task.initial``: its shape checked at load, and the initial decision vector x0 it gives a robot."""

from __future__ import annotations

import math
import numbers
from typing import TYPE_CHECKING, Any

import numpy as np

from coopik.task.errors import Loc, short

if TYPE_CHECKING:
    from coopik.model.robot import CooperativeRobot
    from coopik.task.taskfile import Task

__all__ = ["initial_vector", "normalized"]


def initial_vector(task: Task, robot: CooperativeRobot) -> np.ndarray:
    """x0 (D,) of ``task.initial`` for ``robot``: ``neutral`` (clipped into the bounds), D numbers, or names -> values.

    Raises:
        TaskError: a wrong vector length, an unknown joint name or a value outside ``robot.bounds``.
    """
    init = task.task.initial
    lower, upper = robot.bounds
    x = robot.neutral
    where: dict[int, Loc] = {}  # decision-variable index -> the field that set it
    if isinstance(init, list):
        if len(init) != robot.dof:
            raise task._error(
                ("task", "initial"),
                f"expected {robot.dof} numbers, one per decision variable "
                f"({', '.join(robot.joint_names)}), got {len(init)}",
            )
        x = np.array(init, dtype=np.float64)
        where = {i: ("task", "initial", i) for i in range(robot.dof)}
    elif isinstance(init, dict):
        unknown = [name for name in init if name not in robot.joint_names]
        if unknown:
            raise task._error(
                ("task", "initial", unknown[0]),
                f"unknown joint {unknown[0]!r}; robot.joint_names are: {', '.join(robot.joint_names)}",
            )
        for name, value in init.items():
            i = robot.joint_names.index(name)
            x[i] = value
            where[i] = ("task", "initial", name)
    outside = np.flatnonzero((x < lower) | (x > upper))
    if outside.size:
        i = int(outside[0])
        raise task._error(
            where.get(i, ("task", "initial")),
            f"{float(x[i])!r} for joint {robot.joint_names[i]} is outside its bounds "
            f"[{float(lower[i])!r}, {float(upper[i])!r}] (robot.bounds)",
        )
    return x


def normalized(task: Task, init: Any) -> Any:
    """``task.initial`` as read: ``neutral``, a list of floats or a mapping name -> float (checked, no robot yet)."""
    expected = "'neutral', a list of numbers (one per decision variable) or a mapping joint name -> number"
    if isinstance(init, str):
        if init != "neutral":
            raise task._error(("task", "initial"), f"expected {expected}, got {short(init)}")
        return init
    if isinstance(init, list):
        return [_number(task, v, ("task", "initial", i)) for i, v in enumerate(init)]
    if isinstance(init, dict):
        out = {}
        for name, value in init.items():
            if not isinstance(name, str):
                raise task._error(("task", "initial", name), f"joint names must be text, got {name!r}")
            out[name] = _number(task, value, ("task", "initial", name))
        return out
    raise task._error(("task", "initial"), f"expected {expected}, got {short(init)}")


def _number(task: Task, value: Any, loc: Loc) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
        raise task._error(loc, f"expected a finite number [m or rad], got {short(value)}")
    return float(value)
