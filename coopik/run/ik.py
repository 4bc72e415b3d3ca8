"""Inverse kinematics of one path point: :func:`solve_ik`, over every solver of :func:`algorithms`.

:func:`solve_ik` binds the problem (kept for equal arguments, :func:`coopik.run.problem.bound`)
and solves it (:meth:`~coopik.run.problem.Problem.solve`).
"""

from __future__ import annotations

import numpy as np

from coopik.model.robot import CooperativeRobot
from coopik.problem.paper_objective import ProblemSettings
from coopik.run.problem import bound
from coopik.solvers import DEFAULT_ALGORITHM, IKSolution

__all__ = ["solve_ik"]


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
    obstacles=None,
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
            for the defaults, False: off, or None: on with the defaults where the model has
            collision geometry, off for the paper's population algorithms); the answer's
            ``clearance`` [m] is its least distance.
        obstacles: :class:`coopik.Obstacle` shapes fixed in the world, checked against every link.

    Returns:
        The best configuration found; ``found`` is False, honestly, when the tolerance was not met.

    Raises:
        InputError: NaN/inf or wrongly shaped inputs, ``x_prev`` outside the bounds, or a
            target beyond any reach.
        SettingsError: an unknown algorithm or invalid settings.
    """
    problem = bound(robot, algorithm, settings, objective, orientation, collision, obstacles)
    return problem.solve(target, relative, x_prev, rng=rng, warm_start=warm_start)
