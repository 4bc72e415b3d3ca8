"""Continuity of a tracked motion: the largest step each joint may take between points, and the jumps.

A tracked path is a motion only if consecutive solved points are close: a step larger than the
joint's allowed step is a *jump* (a base heading that unwinds 2π at its bound while the gripper
stays on target, a wrist that spins when an arm leaves its reach and comes back). A point reached
only by a jump is not found. The move from ``x0`` to the first point is not judged: ``x0`` is
wherever the robots start, not a point of the path.

The allowed step per decision variable comes from :data:`DEFAULT_MAX_STEP` (per kind: angles
[rad] and lengths [m]), overridden per kind or per joint name (``max_step={"angle": 0.3,
"mm1_base_theta": 1.0}``). A timed task is judged by the same steps: its times come from
:func:`coopik.retime` after tracking, which slows the motion to the limits rather than jump.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from coopik.exceptions import SettingsError

if TYPE_CHECKING:
    from coopik.model.robot import CooperativeRobot

__all__ = ["DEFAULT_MAX_STEP", "StepLimits", "Jumps", "step_limits", "find_jumps"]

# The largest step between consecutive path points, per kind of decision variable. The paper's
# paths move every joint by at most 0.011 per point; the jumps this catches are 3-6 rad.
DEFAULT_MAX_STEP: dict[str, float] = {"angle": 0.5, "length": 0.2}  # [rad], [m]


@dataclass(frozen=True)
class StepLimits:
    """The largest step each decision variable may take between consecutive path points."""

    allowed: np.ndarray  # (D,) [m or rad per variable]
    spec: dict  # what was asked, for summaries: kinds and joint names -> step [m or rad]

    def summary(self) -> dict:
        """The limits as ``summary.json`` records them."""
        return dict(self.spec)


@dataclass(frozen=True)
class Jumps:
    """The jumps of K consecutive solved points (each against the point before it)."""

    joint: np.ndarray  # (K,) int64 the variable of the largest step over its allowed one (-1: no jump)
    step: np.ndarray  # (K,) [m or rad] that variable's step (0 where there is no jump)

    @property
    def mask(self) -> np.ndarray:
        """(K,) bool: the point is reached only by a jump."""
        return self.joint >= 0


def step_limits(robot: CooperativeRobot, max_step: Mapping[str, float] | bool | None = None) -> StepLimits | None:
    """The allowed step of every decision variable of ``robot``, or None when continuity is not checked.

    Args:
        robot: the :class:`~coopik.CooperativeRobot`.
        max_step: None for :data:`DEFAULT_MAX_STEP`; False to check no continuity; or a mapping of
            kinds (``angle`` [rad], ``length`` [m]) and joint names (a decision variable's name, as
            in ``robot.joint_names``) to their largest step, over the defaults.

    Raises:
        SettingsError: an unknown key, or a step that is not a positive number.
    """
    if max_step is False:
        return None
    if max_step is None or max_step is True:
        max_step = {}
    if not isinstance(max_step, Mapping):
        raise SettingsError(
            f"max_step must be a mapping of 'angle', 'length' or joint names to steps [rad or m], or false; "
            f"got {max_step!r}",
            field="max_step",
        )
    names = list(robot.joint_names)
    spec = dict(DEFAULT_MAX_STEP)
    for key, value in max_step.items():
        if key not in DEFAULT_MAX_STEP and key not in names:
            raise SettingsError(
                f"max_step: unknown key {key!r}; expected 'angle', 'length' or a joint name",
                field="max_step",
                choices=[*DEFAULT_MAX_STEP, *names],
            )
        if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)) or not value > 0:
            raise SettingsError(f"max_step.{key} must be a positive number [rad or m], got {value!r}", field="max_step")
        spec[key] = float(value)
    angular = np.asarray(robot.angular, dtype=bool)
    allowed = np.where(angular, spec["angle"], spec["length"]).astype(float)
    for j, name in enumerate(names):
        if name in spec:
            allowed[j] = spec[name]
    return StepLimits(allowed, spec)


def find_jumps(x: np.ndarray, before: np.ndarray | None, allowed: np.ndarray) -> Jumps:
    """The jumps of the points ``x`` (K, D), each against the point before it.

    Args:
        x: (K, D) consecutive solved points.
        before: (D,) the solved point before ``x[0]``, or None when ``x[0]`` is the path's first
            point (its move from x0 is not judged).
        allowed: (D,) each variable's allowed step.
    """
    K = x.shape[0]
    joint = np.full(K, -1, dtype=np.int64)
    step = np.zeros(K)
    if K == 0:
        return Jumps(joint, step)
    previous = np.vstack([x[:1] if before is None else before[None], x[:-1]])
    steps = np.abs(x - previous)
    ratio = steps / allowed
    worst = np.argmax(ratio, axis=1)
    over = ratio[np.arange(K), worst] > 1.0
    if before is None:
        over[0] = False
    joint[over] = worst[over]
    step[over] = steps[np.flatnonzero(over), worst[over]]
    return Jumps(joint, step)
