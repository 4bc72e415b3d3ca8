"""The velocity and acceleration limits a timed motion keeps, one per decision variable, and where each comes from.

Velocity: the model's ``<limit velocity>`` (``robot.model.velocityLimit`` at the variable's
velocity index; a mimic follower's limit divided by its multiplier bounds its leader too), else,
for the mobile base a team adds (``base: planar|floating``), the member's ``base_velocity``
(:data:`coopik.model.team.BASE_VELOCITY` by default), else :data:`DEFAULT_VELOCITY`; Pinocchio
stores "no limit" as 0 or inf. Acceleration: a URDF has none, so the member's
``base_acceleration`` for a team's base, else :data:`DEFAULT_ACCELERATION`. Limits given by name
replace either (``velocity={"mm1_base_x": 0.3}``, ``acceleration={"default": 1.0, ...}``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from coopik.exceptions import InputError

if TYPE_CHECKING:
    from coopik.model.robot import CooperativeRobot

__all__ = ["Limits", "joint_limits", "DEFAULT_VELOCITY", "DEFAULT_ACCELERATION", "DEFAULT_KEY"]

DEFAULT_VELOCITY = 1.0  # [m/s or rad/s] a variable the model gives no velocity limit (but a team's mobile base)
DEFAULT_ACCELERATION = 2.0  # [m/s^2 or rad/s^2] a variable without its own acceleration limit
DEFAULT_KEY = "default"  # the key of an acceleration mapping that sets every variable without its own


@dataclass(frozen=True)
class Limits:
    """Per decision variable: the limits a timed motion keeps, and where each came from."""

    velocity: np.ndarray  # (D,) [m/s or rad/s] |x_dot_j| <= velocity[j]
    acceleration: np.ndarray  # (D,) [m/s^2 or rad/s^2] |x_ddot_j| <= acceleration[j]
    velocity_source: tuple[str, ...]  # (D,) "model", "mimic", "team base", "default" or "given"
    acceleration_source: tuple[str, ...]  # (D,) "team base", "default" or "given"

    def summary(self, names: list[str]) -> dict:
        """The limits as ``{name: [value, source]}`` per kind, for ``summary.json``."""
        return {
            "velocity": {n: [float(v), s] for n, v, s in zip(names, self.velocity, self.velocity_source)},
            "acceleration": {n: [float(a), s] for n, a, s in zip(names, self.acceleration, self.acceleration_source)},
        }


def _positive(value: object, name: str) -> float:
    try:
        number = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        number = float("nan")
    if isinstance(value, bool) or not (np.isfinite(number) and number > 0):
        raise InputError(f"the limit of '{name}' must be a positive finite number, got {value!r}", name=name)
    return number


def _base_limits(robot: CooperativeRobot) -> dict[int, tuple[float, float]]:
    """Variable index -> (velocity, acceleration) of each mobile base a team added (none for other robots)."""
    from coopik.model.team import TeamMember

    out: dict[int, tuple[float, float]] = {}
    for data in (robot.spec or {}).get("team", []):
        member = TeamMember(**data)
        if member.base == "fixed":
            continue
        joint = f"{member.prefix}base:"  # compose_team names the added joint <prefix>base
        for i, name in enumerate(robot.joint_names):
            if name.startswith(joint):
                kind = 1 if robot.angular[i] else 0
                out[i] = (member.base_velocity[kind], member.base_acceleration[kind])
    return out


def _model_velocity(robot: CooperativeRobot) -> tuple[np.ndarray, list[str]]:
    model = robot.model
    limit = np.asarray(model.velocityLimit, dtype=float)
    velocity = limit[robot.variables.v_of_x].copy()
    velocity[~(np.isfinite(velocity) & (velocity > 0))] = np.inf
    source = ["model" if np.isfinite(v) else "" for v in velocity]
    for follower, (leader, m, _) in robot.mimic.items():
        own = limit[model.joints[model.getJointId(follower)].idx_v]
        i = robot.joint_names.index(leader)
        if m != 0.0 and np.isfinite(own) and own > 0 and own / abs(m) < velocity[i]:
            velocity[i], source[i] = own / abs(m), "mimic"
    return velocity, source


def _named(values: Mapping, names: list[str], what: str) -> dict[int, float]:
    out = {}
    for name, value in values.items():
        if name not in names:
            raise InputError(
                f"{what} limit given for '{name}', which is not a decision variable; they are: {', '.join(names)}",
                name=str(name),
            )
        out[names.index(name)] = _positive(value, str(name))
    return out


def joint_limits(
    robot: CooperativeRobot,
    velocity: Mapping[str, float] | None = None,
    acceleration: float | Mapping[str, float] | None = None,
) -> Limits:
    """The velocity and acceleration limits of ``robot``'s decision variables (see the module's notes).

    Args:
        robot: the robot whose model gives the velocity limits.
        velocity: ``variable name -> limit`` [m/s or rad/s] replacing the model's.
        acceleration: one limit for every variable without its own, or ``variable name ->
            limit`` [m/s^2 or rad/s^2], its ``"default"`` key for the others.

    Raises:
        InputError: a name that is not a decision variable, or a limit that is not a positive
            finite number (its ``name`` says which).
    """
    names = list(robot.joint_names)
    bases = _base_limits(robot)
    v, v_source = _model_velocity(robot)
    for i in range(robot.dof):
        if not np.isfinite(v[i]):
            v[i], v_source[i] = (bases[i][0], "team base") if i in bases else (DEFAULT_VELOCITY, "default")
    for i, value in _named(velocity or {}, names, "a velocity").items():
        v[i], v_source[i] = value, "given"
    if acceleration is None or isinstance(acceleration, Mapping):
        given = dict(acceleration or {})
        default = _positive(given.pop(DEFAULT_KEY), DEFAULT_KEY) if DEFAULT_KEY in given else None
    else:
        given, default = {}, _positive(acceleration, DEFAULT_KEY)
    a = np.full(robot.dof, DEFAULT_ACCELERATION if default is None else default)
    a_source = ["default" if default is None else "given"] * robot.dof
    for i, (_, base) in bases.items():
        a[i], a_source[i] = base, "team base"
    for i, value in _named(given, names, "an acceleration").items():
        a[i], a_source[i] = value, "given"
    return Limits(v, a, tuple(v_source), tuple(a_source))
