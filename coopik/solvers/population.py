"""The population algorithms of :mod:`coopik.optimizers` as solvers: the paper's method.

Each point minimises the paper's f'(x) (eqs. 11-18, :class:`~coopik.problem.paper_objective.CooperativeIKProblem`)
with a fresh population (Algorithm 1), exactly as in coopik 0.1, so ``sde`` and the
baselines give the same numbers for the same seed. A point with orientation goals or collision
avoidance minimises :class:`~coopik.problem.goal_objective.GoalProblem` instead: f' plus the axis goals'
chords and the clearance shortfall.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from coopik.exceptions import BoundsError
from coopik.optimizers import get, minimize
from coopik.problem.goal_objective import GoalProblem
from coopik.problem.paper_objective import PAPER_TOLERANCE, CooperativeIKProblem
from coopik.solvers.base import IKSolution, Solver

if TYPE_CHECKING:
    from coopik._core.seeds import Seed
    from coopik.goals.resolved import Goals
    from coopik.model.robot import CooperativeRobot
    from coopik.problem.paper_objective import ProblemSettings

__all__ = ["PopulationSolver"]


class PopulationSolver(Solver):
    """A registered population algorithm (``sde``, ``de``, ``cfpso``, ``fpa``, ``kabc``) as a solver."""

    default_tolerance = PAPER_TOLERANCE

    def __init__(self, algorithm: str) -> None:
        optimizer = get(algorithm)
        self.name = optimizer.name
        self.summary = optimizer.summary
        self.settings_class = optimizer.settings_class

    def check_robot(self, robot: CooperativeRobot) -> None:
        """Raise :class:`BoundsError` if a variable has no bounds to draw the population within."""
        unbounded = robot.unbounded()
        if unbounded:
            raise BoundsError(
                f"'{self.name}' draws its population within the bounds, and {', '.join(unbounded)} have none; "
                "give them bounds (robot bounds, or the task's robot.bounds), or use 'hybrid' or 'lm', which need none"
            )

    def solve(
        self,
        robot: CooperativeRobot,
        target: np.ndarray,
        relative: np.ndarray,
        x_prev: np.ndarray,
        objective: ProblemSettings,
        settings: Any,
        rng: Seed,
        *,
        warm_start: bool = False,
        goals: Goals | None = None,
    ) -> IKSolution:
        """Solve one point by the population algorithm on the paper's objective (see :meth:`Solver.solve`).

        With ``goals`` the objective also holds the axis goals and the clearance
        (:class:`~coopik.problem.goal_objective.GoalProblem`); ``errors`` are still the position errors.
        """
        if goals is None:
            problem = CooperativeIKProblem(robot, target, relative, x_prev, objective)
        else:
            problem = GoalProblem.from_goals(robot, target, relative, x_prev, objective, goals)
        res = minimize(
            problem,
            robot.bounds,
            algorithm=self.name,
            settings=settings,
            rng=rng,
            x0=problem.x_prev if warm_start else None,
        )
        step = np.abs(res.x - problem.x_prev)
        return IKSolution(
            x=res.x,
            errors=res.errors[: robot.n_ee],  # type: ignore[index]  # a cooperative problem reports its errors
            motion=float(np.linalg.norm(step)),
            max_step=float(step.max()),
            found=res.found,
            in_bounds=bool(robot.in_bounds(res.x)[0]),
            fun=res.fun,
            generations=res.generations,
            evaluations=res.evaluations,
            time=res.time,
            phase="global",
        )

    def _warm_up(self, robot: CooperativeRobot) -> None:
        x = robot.middle
        self._one_generation(robot, CooperativeIKProblem(robot, robot.positions(x)[0, 0], self._zeros(robot), x))

    def _warm_up_goals(self, robot: CooperativeRobot, goals: Goals) -> None:
        x = robot.middle
        if robot.tree_arrays is not None:  # the goal objective runs on the compiled kinematics only
            problem = GoalProblem.from_goals(robot, robot.positions(x)[0, 0], self._zeros(robot), x, None, goals)
            self._one_generation(robot, problem)

    @staticmethod
    def _zeros(robot: CooperativeRobot) -> np.ndarray:
        return np.zeros((robot.n_ee - 1, 3))

    def _one_generation(self, robot: CooperativeRobot, problem: CooperativeIKProblem) -> None:
        x = robot.middle
        box = (
            np.where(np.isfinite(robot.lower), robot.lower, x - 1.0),
            np.where(np.isfinite(robot.upper), robot.upper, x + 1.0),
        )
        minimize(problem, box, algorithm=self.name, settings=self.settings_class(max_generations=1), rng=0)
