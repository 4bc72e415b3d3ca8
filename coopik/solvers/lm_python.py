"""``lm`` on Pinocchio's kinematics, for the models the compiled kinematics does not cover.

The same ask/tell kernels (:mod:`coopik.solvers.lm_kernels`) as the compiled drivers, with the
residual and Jacobian from the robot's Pinocchio backend: one algorithm, two backends.
"""

from __future__ import annotations

import time

import numpy as np

from coopik.exceptions import SettingsError
from coopik.solvers.lm_kernels import DONE, local_ask, local_result, local_state, local_tell

__all__ = ["python_run", "python_track"]


def python_run(robot, x_start, x_prev, targets, kernel, seed):
    """One local solve with the compiled ask/tell kernels and Pinocchio's kinematics: ``(x, found, evaluations, starts)``."""
    if kernel.goal_frames.shape[0] or kernel.pairs.shape[0]:
        raise SettingsError(
            "orientation targets and collision avoidance need the compiled kinematics; "
            "this robot runs on the Pinocchio backend"
        )
    D, m = robot.dof, 3 * targets.shape[0]
    state = local_state(D, m, np.clip(x_start, kernel.lower, kernel.upper))
    while state[0][0] != DONE:
        xt = local_ask(state, kernel, x_prev)
        if state[0][0] == DONE:
            break
        pos, _, jac = robot.jacobians(xt)
        local_tell(
            state,
            kernel,
            x_prev,
            seed,
            np.ascontiguousarray((targets - pos[0]).ravel()),
            np.ascontiguousarray(jac[0][:, :3, :].reshape(m, D)),
        )
    return local_result(state)


def python_track(robot):
    """:func:`~coopik.solvers.lm_kernels.local_track`'s contract on Pinocchio's kinematics."""

    def track(targets, x_prev, tree, kernel, seeds, X, evaluations, starts, cost):
        prev = x_prev
        for k in range(targets.shape[0]):
            begin = time.perf_counter()
            X[k], found, evaluations[k], starts[k] = python_run(robot, prev, prev, targets[k], kernel, int(seeds[k]))
            cost[k] = time.perf_counter() - begin
            if not found:
                return k
            prev = X[k]
        return targets.shape[0]

    return track
