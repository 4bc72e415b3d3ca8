"""Helpers of the coopik.optimizers tests: a test function, a box, and the cooperative problem."""

from __future__ import annotations

import numpy as np

import coopik
from coopik import paper
from coopik.problem.paper_objective import CooperativeIKProblem


def sphere(X: np.ndarray) -> np.ndarray:
    """sum(x_j^2) per row of X (N, D)."""
    return np.sum(X**2, axis=1)


def box(d: int, half: float) -> tuple[np.ndarray, np.ndarray]:
    """The bounds of [-half, half]^d."""
    return -half * np.ones(d), half * np.ones(d)


def cooperative_problem() -> tuple[coopik.CooperativeRobot, CooperativeIKProblem]:
    """The youBot pair and a reachable target from the paper's part-1 x0 and relative vector."""
    robot = coopik.CooperativeRobot.youbots()
    return robot, CooperativeIKProblem(robot, [0.55, 0.0, 0.40], paper.RELATIVE, paper.x0(1))
