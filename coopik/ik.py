"""Inverse kinematics of one path point: :func:`solve_ik`."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .exceptions import InputError
from .optimizers import OptimizerSettings, get, minimize
from .problem import CooperativeIKProblem, ProblemSettings
from .robot import CooperativeRobot

__all__ = ["IKSolution", "solve_ik", "check_reach", "warm_up"]


@dataclass
class IKSolution:
    """The configuration found for one point and how good it is."""

    x: np.ndarray  # (D,) configuration [m or rad, per joint]
    errors: np.ndarray  # (n_ee,) position error of each end-effector [m]
    motion: float  # ||x - x_prev|| [mixed m and rad, as the paper's eq. 14]
    max_step: float  # largest single-joint change |x_j - x_prev_j| [m or rad]
    found: bool  # every error below the tolerance (and inside the bounds with strict_bounds)
    in_bounds: bool  # x lies within the bounds
    fun: float  # f'(x), the objective value
    generations: int  # generations the optimizer ran
    evaluations: int  # objective evaluations
    time: float  # wall time of the solve [s]


def check_reach(robot: CooperativeRobot, targets: np.ndarray) -> None:
    """Raise :class:`InputError` if a target lies beyond any reach of its end-effector."""
    reach = robot.reach()
    for name, target, bound in zip(robot.end_effectors, targets, reach):
        distance = float(np.linalg.norm(target))
        if distance > bound:
            raise InputError(
                f"the target of '{name}' {np.round(target, 4).tolist()} is {distance:.3f} m from the world origin, "
                f"beyond the {bound:.3f} m that the chain can reach at most"
            )


def warm_up(robot: CooperativeRobot, algorithm: str = "sde") -> None:
    """Compile (or load from numba's cache) the kernels ``algorithm`` needs, so that timed
    solves measure solving, not just-in-time compilation."""
    opt = get(algorithm)
    settings = opt.settings_class(max_generations=1)
    problem = CooperativeIKProblem(robot, robot.positions(robot.middle)[0, 0], np.zeros((robot.n_ee - 1, 3)), robot.middle)
    minimize(problem, robot.bounds, algorithm=algorithm, settings=settings, rng=0)


def solve_ik(
    robot: CooperativeRobot,
    target: np.ndarray,
    relative: np.ndarray,
    x_prev: np.ndarray,
    algorithm: str = "sde",
    settings: OptimizerSettings | None = None,
    rng: np.random.Generator | int | None = 0,
    *,
    objective: ProblemSettings | None = None,
    warm_start: bool = False,
) -> IKSolution:
    """Solve the cooperative IK of one point (the paper's Algorithm 1).

    Args:
        robot: the cooperative robot.
        target: (3,) master end-effector target p_1* [m].
        relative: (n_ee - 1, 3) vectors p_k* - p_1* in the world frame [m].
        x_prev: (D,) previous configuration (within the bounds).
        algorithm: a name from :func:`coopik.optimizers.names`.
        settings: the algorithm's settings (paper defaults when None).
        rng: seed or ``numpy.random.Generator``.
        objective: weights, tolerance and stop rule of eqs. 11-18.
        warm_start: put ``x_prev`` into the initial population (an extension; the paper
            draws the whole population anew at every point).

    Returns:
        The best configuration found; ``found`` is False, honestly, when the tolerance was not met.

    Raises:
        InputError: NaN/inf or wrongly shaped inputs, ``x_prev`` outside the bounds, or a
            target beyond any reach.
    """
    get(algorithm)  # unknown names fail before any work
    problem = CooperativeIKProblem(robot, target, relative, x_prev, objective)
    check_reach(robot, problem.targets)
    res = minimize(
        problem, robot.bounds, algorithm=algorithm, settings=settings, rng=rng, x0=problem.x_prev if warm_start else None
    )
    step = np.abs(res.x - problem.x_prev)
    return IKSolution(
        x=res.x,
        errors=res.errors,
        motion=float(np.linalg.norm(step)),
        max_step=float(step.max()),
        found=res.found,
        in_bounds=bool(robot.in_bounds(res.x)[0]),
        fun=res.fun,
        generations=res.generations,
        evaluations=res.evaluations,
        time=res.time,
    )
