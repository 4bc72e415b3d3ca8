"""Inverse kinematics of one path point: :func:`solve_ik`, over every solver of :func:`algorithms`."""

from __future__ import annotations

import numpy as np

from coopik.exceptions import InputError, SettingsError
from coopik.goals import resolve_goals
from coopik.goals.positions import real_array
from coopik.model.kinematics.compiled import all_finite, within_reach
from coopik.model.robot import CooperativeRobot
from coopik.problem.paper_objective import ProblemSettings, relative_array
from coopik.solvers import DEFAULT_ALGORITHM, IKSolution, algorithms, get_solver

__all__ = ["IKSolution", "solve_ik", "check_reach", "check_target", "resolve_objective", "warm_up", "algorithms"]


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


def _plain(robot: CooperativeRobot, target, relative, x_prev) -> bool:
    """Whether the arrays are what a compiled solve takes as they are: C-contiguous float64 of the right shapes."""
    for arr, shape in ((target, (3,)), (relative, (robot.n_ee - 1, 3)), (x_prev, (robot.dof,))):
        if type(arr) is not np.ndarray or arr.shape != shape or arr.dtype != np.float64 or not arr.flags.c_contiguous:
            return False
    return True


def warm_up(robot: CooperativeRobot, algorithm: str = DEFAULT_ALGORITHM, goals=None) -> None:
    """Compile (or load from numba's cache) the kernels ``algorithm`` needs (with ``goals``: theirs too).

    Timed solves then measure solving, not just-in-time compilation.
    """
    get_solver(algorithm).warm_up(robot, goals)


def solve_ik(
    robot: CooperativeRobot,
    target: np.ndarray,
    relative: np.ndarray,
    x_prev: np.ndarray,
    algorithm: str = DEFAULT_ALGORITHM,
    settings=None,
    rng: np.random.Generator | int | None = 0,
    *,
    objective: ProblemSettings | None = None,
    warm_start: bool = False,
    orientation=None,
    collision=None,
) -> IKSolution:
    """Solve the cooperative IK of one point.

    Args:
        robot: the cooperative robot.
        target: (3,) master end-effector target p_1* [m].
        relative: (n_ee - 1, 3) vectors p_k* - p_1* in the world frame [m].
        x_prev: (D,) previous configuration (within the bounds); the answer moves least from it.
        algorithm: a name from :func:`coopik.algorithms`: ``hybrid`` (default), ``lm``, or a
            population algorithm such as ``sde`` (the paper's Algorithm 1).
        settings: the algorithm's settings (its defaults when None; see :func:`coopik.make_settings`).
        rng: seed or ``numpy.random.Generator``; the same seed gives the same answer.
        objective: the tolerance (None: 1e-9 m for ``lm``/``hybrid``, the paper's 1e-4 m for the
            population algorithms) and the paper objective's weights and stop rule.
        warm_start: put ``x_prev`` into a population's first generation (an extension of the
            paper, which draws the population anew at every point; population algorithms only).
        orientation: one :class:`~coopik.goals.Orientation` (or None: free) per end-effector, or
            None; the answer's ``orientation_errors`` [rad] say how well they hold.
        collision: collision avoidance (:class:`~coopik.goals.CollisionSettings`, a mapping, True
            for the defaults, or None: off); the answer's ``clearance`` [m] is its least distance.

    Returns:
        The best configuration found; ``found`` is False, honestly, when the tolerance was not met.

    Raises:
        InputError: NaN/inf or wrongly shaped inputs, ``x_prev`` outside the bounds, or a
            target beyond any reach.
        SettingsError: an unknown algorithm or invalid settings.
    """
    solver = get_solver(algorithm)  # unknown names fail before any work
    solver.check_robot(robot)
    settings = solver.check_settings(settings)
    objective = resolve_objective(objective, solver)
    goals = None if orientation is None and collision is None else resolve_goals(robot, orientation, collision)
    if goals is None and _plain(robot, target, relative, x_prev):
        # a compiled solver checks the values in its own call; a wrong one falls through to the
        # checks below, which say what is wrong
        solution = solver.solve_checked(robot, target, relative, x_prev, objective, settings, rng)
        if solution is not None:
            return solution
    target = check_target(target)
    relative = relative_array(relative, robot.n_ee)
    x_prev = robot.check_configuration(x_prev, "x_prev")
    targets = np.empty((robot.n_ee, 3))
    targets[0] = target
    targets[1:] = target + relative
    check_reach(robot, targets)
    if goals is None:
        return solver.solve(robot, target, relative, x_prev, objective, settings, rng, warm_start=warm_start)
    solution = solver.solve(
        robot, target, relative, x_prev, objective, settings, rng, warm_start=warm_start, goals=goals
    )
    errors, clearance = goals.measure(robot, solution.x[None])
    solution.orientation_errors = None if errors is None else errors[0]
    solution.clearance = None if clearance is None else float(clearance[0])
    solution.found = bool(
        solution.found and goals.met(solution.orientation_errors, solution.clearance, objective.angle_tolerance)
    )
    return solution
