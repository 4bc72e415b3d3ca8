"""The checks in front of every solve: targets, reach, the resolved objective, a path's points."""

from __future__ import annotations

import numpy as np

from coopik.exceptions import InputError, SettingsError
from coopik.goals.positions import real_array
from coopik.model.kinematics.compiled import all_finite, within_reach
from coopik.model.robot import CooperativeRobot
from coopik.paths import MAX_POINTS
from coopik.problem.paper_objective import ProblemSettings
from coopik.solvers import DEFAULT_ALGORITHM, get_solver

__all__ = ["check_reach", "check_target", "check_path", "check_path_reach", "resolve_objective", "is_plain", "warm_up"]


def check_reach(robot: CooperativeRobot, targets: np.ndarray) -> None:
    """Raise :class:`InputError` if a target lies beyond any reach of its end-effector."""
    reach = robot.reach()
    if within_reach(targets, reach):  # compiled: this check sits in front of every solve
        return
    distance = np.linalg.norm(targets, axis=1)
    for name, target, d, bound in zip(robot.end_effectors, targets, distance, reach):
        if d > bound:
            raise InputError(
                f"the target of '{name}' {np.round(target, 4).tolist()} is {d:.3f} m from the world origin, "
                f"beyond the {bound:.3f} m that the chain can reach at most"
            )


def check_target(target) -> np.ndarray:
    """``target`` as a finite (3,) float array [m], or an :class:`InputError`."""
    if isinstance(target, np.ndarray) and target.shape == (3,) and target.dtype == np.float64:
        if all_finite(target.reshape(1, 3)):
            return target
    arr = real_array(target, "target", "3 numbers [m]")
    if arr.shape != (3,):
        raise InputError(f"target must have shape (3,), got {arr.shape}")
    if not np.isfinite(arr).all():
        raise InputError(f"target has NaN or infinite entries: {arr.tolist()}")
    return arr


def resolve_objective(objective: ProblemSettings | None, solver) -> ProblemSettings:
    """The objective settings with the tolerance filled in from the solver's default."""
    if objective is None:
        # ProblemSettings is frozen: one resolved default per solver tolerance serves every call
        default = _RESOLVED_DEFAULTS.get(solver.default_tolerance)
        if default is None:
            default = _RESOLVED_DEFAULTS[solver.default_tolerance] = ProblemSettings().resolved(
                solver.default_tolerance
            )
        return default
    if not isinstance(objective, ProblemSettings):
        raise SettingsError(
            f"objective must be a ProblemSettings (see ProblemSettings.from_dict), got {type(objective).__name__}"
        )
    return objective if objective.tolerance is not None else objective.resolved(solver.default_tolerance)


_RESOLVED_DEFAULTS: dict[float, ProblemSettings] = {}


def is_plain(robot: CooperativeRobot, target, relative, x_prev) -> bool:
    """Whether the arrays are what a compiled solve takes as they are: C-contiguous float64 of the right shapes."""
    for arr, shape in ((target, (3,)), (relative, (robot.n_ee - 1, 3)), (x_prev, (robot.dof,))):
        if type(arr) is not np.ndarray or arr.shape != shape or arr.dtype != np.float64 or not arr.flags.c_contiguous:
            return False
    return True


def warm_up(robot: CooperativeRobot, algorithm: str = DEFAULT_ALGORITHM, goals=None, *, rescue: bool = True) -> None:
    """Compile (or load from numba's cache) the kernels ``algorithm`` needs (with ``goals``: theirs too).

    Timed solves then measure solving, not just-in-time compilation. ``rescue=False``: only
    what tracking runs at every point (:meth:`coopik.solvers.Solver.warm_up`).
    """
    get_solver(algorithm).warm_up(robot, goals, rescue=rescue)


def check_path(path) -> np.ndarray:
    """``path`` as a finite (M, 3) float array [m] of at most :data:`coopik.paths.MAX_POINTS` points, or an :class:`InputError`."""
    try:
        path = np.asarray(path, dtype=float)
    except (TypeError, ValueError):
        raise InputError("path must be numbers of shape (M, 3)", name="path") from None
    if path.ndim != 2 or path.shape[1] != 3 or path.shape[0] < 1:
        raise InputError(f"path must have shape (M, 3) with M >= 1, got {path.shape}", name="path")
    if path.shape[0] > MAX_POINTS:
        raise InputError(
            f"path has {path.shape[0]} points; at most {MAX_POINTS} (coopik.paths.MAX_POINTS)", name="path"
        )
    if not np.all(np.isfinite(path)):
        bad = int(np.flatnonzero(~np.all(np.isfinite(path), axis=1))[0])
        raise InputError(f"path point {bad} is not finite: {path[bad].tolist()}", name="path")
    return path


def check_path_reach(robot: CooperativeRobot, targets: np.ndarray) -> None:
    """Raise :class:`InputError` naming the first path point (targets (M, n_ee, 3) [m]) beyond reach.

    Every target is checked before the first solve, so no run dies midway.
    """
    too_far = np.linalg.norm(targets, axis=2) > robot.reach()
    if too_far.any():
        k = int(np.flatnonzero(too_far.any(axis=1))[0])
        try:
            check_reach(robot, targets[k])
        except InputError as err:
            raise InputError(f"path point {k}: {err}", name="path") from None
