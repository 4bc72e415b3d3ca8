"""A warm solve with goals, checked, solved and measured in one compiled call.

:func:`~coopik.solvers.lm_loops.local_checked` for a point with axis goals, collision avoidance
or both: the answer's orientation errors and clearance are measured in the same call, from the
answer's own placements, and judged against their tolerances there. A bound problem with goals
then costs little more than its compiled solve; measuring the answer in Python cost more than
solving it (about 0.04 ms for two axis goals).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numba import njit

from coopik._core.caches import cache_for
from coopik.model.collision.clearance import LANE0, NO_HINT, lane_clearance
from coopik.model.kinematics.compiled import frame_rotation, placements
from coopik.model.kinematics.tree import TreeArrays
from coopik.solvers.base import IKSolution
from coopik.solvers.lm_kernels import LocalKernel
from coopik.solvers.lm_loops import CHECKED, _check_inputs, _measured, _run, _workspace, specialised

if TYPE_CHECKING:
    from coopik.goals.resolved import Goals
    from coopik.model.robot import CooperativeRobot

__all__ = ["local_goal_checked", "takes", "goal_checked_point", "found_solution"]


@njit(cache=True, nogil=True)
def local_goal_checked(
    target,
    relative,
    x_prev,
    joint_ints,
    joint_reals,
    frame_ints,
    frame_reals,
    lower_margin,
    upper_margin,
    span,
    tolerance,
    max_iterations,
    refine_iterations,
    restarts,
    near_restarts,
    near_scale,
    damping,
    goal_frames,
    goal_axes,
    obj_ints,
    obj_reals,
    pairs,
    clearance_row,
    rows,
    axes,
    directions,
    angle_tolerance,
    clearance,
    seed,
    lower,
    upper,
    reach,
):
    """Check a warm solve's inputs, solve it from ``x_prev`` with its goals and measure the answer.

    Args:
        target: (3,) master target [m].
        relative: (n_ee - 1, 3) p_k* - p_1* [m].
        x_prev: (D,) previous configuration, the start.
        joint_ints: the :class:`~coopik.model.kinematics.TreeArrays` fields, in order (also the next three).
        joint_reals: see ``joint_ints``.
        frame_ints: see ``joint_ints``.
        frame_reals: see ``joint_ints``.
        lower_margin: the :class:`~coopik.solvers.lm_kernels.LocalKernel` fields, in order, the
            goals' included (also the next fifteen; :func:`~coopik.solvers.lm_loops.specialised`:
            None where a kind of goal is absent). Fields, not the named tuples: numba types a
            named tuple from Python far more slowly than its arrays.
        upper_margin: see ``lower_margin``.
        span: see ``lower_margin``.
        tolerance: see ``lower_margin``.
        max_iterations: see ``lower_margin``.
        refine_iterations: see ``lower_margin``.
        restarts: see ``lower_margin``.
        near_restarts: see ``lower_margin``.
        near_scale: see ``lower_margin``.
        damping: see ``lower_margin``.
        goal_frames: see ``lower_margin``.
        goal_axes: see ``lower_margin``.
        obj_ints: see ``lower_margin``.
        obj_reals: see ``lower_margin``.
        pairs: see ``lower_margin``.
        clearance_row: see ``lower_margin`` (the kernel's ``clearance``, the row's target).
        rows: (G, 3) the axis goals' target rows, their weighted world directions.
        axes: (G, 3) each axis goal's unit tool axis in its end-effector frame.
        directions: (G, 3) each axis goal's unit world direction.
        angle_tolerance: [rad] an orientation error below it meets its goal.
        clearance: [m] the clearance asked for (-inf without collision avoidance).
        seed: the restarts' seed.
        lower: (D,) the robot's lower bounds (the answer must lie within them).
        upper: (D,) the robot's upper bounds.
        reach: (n_ee,) each end-effector's largest distance from the world origin [m].

    Returns:
        ``(status, out, reached, found, evaluations, starts, motion, max_step, fun)`` with ``out``
        the answer x (D,), its position errors (n_ee,) [m], its orientation errors (n_ee,) [rad]
        (NaN for an end-effector without an axis goal; a frame's first goal measures it) and its
        clearance [m] (inf without pairs). ``reached``: the local solve's own verdict (every row
        below the tolerance); ``found``: positions, bounds, angles and clearance all measured met. When ``status`` is not :data:`~coopik.solvers.lm_loops.CHECKED` nothing was
        solved, and the Python checks say what is wrong.
    """
    D, n_ee = x_prev.shape[0], reach.shape[0]
    G = rows.shape[0]
    positions = np.empty((n_ee, 3))
    status = _check_inputs(target, relative, x_prev, lower, upper, reach, positions)
    out = np.empty(D + 2 * n_ee + 1)
    if status != CHECKED:
        return status, out, False, False, 0, 0, 0.0, 0.0, 0.0
    targets = np.empty((n_ee + G, 3))
    for e in range(n_ee):
        for a in range(3):
            targets[e, a] = positions[e, a]
    for g in range(G):
        for a in range(3):
            targets[n_ee + g, a] = rows[g, a]
    tree = TreeArrays(joint_ints, joint_reals, frame_ints, frame_reals)
    kernel = LocalKernel(
        lower_margin,
        upper_margin,
        span,
        tolerance,
        max_iterations,
        refine_iterations,
        restarts,
        near_restarts,
        near_scale,
        damping,
        goal_frames,
        goal_axes,
        obj_ints,
        obj_reals,
        pairs,
        clearance_row,
    )
    workspace = _workspace(tree, D, n_ee + G, x_prev, kernel)
    x, reached, evaluations, starts = _run(workspace, x_prev, x_prev, targets, tree, kernel, seed)
    x = x.copy()
    found = reached
    errors, motion, max_step, fun, found = _measured(workspace, x, found, x_prev, targets, tree, kernel, lower, upper)
    for j in range(D):
        out[j] = x[j]
    for e in range(n_ee):
        out[D + e] = errors[e]
        out[D + n_ee + e] = np.nan
    ji, jf, fi, ff = tree
    R, P, c, s, _, Rf, near = workspace[1]
    placements(x.reshape(1, D), ji, jf, False, R, P, c, s)  # every axis: the spin joints turn the tools
    if goal_frames is not None:
        _axis_angles(goal_frames, axes, directions, fi, ff, R, Rf, out[D + n_ee : D + 2 * n_ee])
    for e in range(n_ee):
        if out[D + n_ee + e] >= angle_tolerance:
            found = False
    least = math.inf
    if pairs is not None:
        world, spheres, bounds, witness, scratch, _, _ = near
        least, _ = lane_clearance(
            LANE0, ji, jf, obj_ints, obj_reals, pairs, R, P, world, spheres, bounds, witness, scratch, np.empty(0),
            NO_HINT, math.inf,
        )  # fmt: skip
    out[D + 2 * n_ee] = least
    if not least >= clearance:
        found = False
    return status, out, reached, found, evaluations, starts, motion, max_step, fun


@njit(cache=True, nogil=True)
def _axis_angles(goal_frames, axes, directions, fi, ff, R, Rf, angles):
    """Each end-effector's orientation error [rad] into ``angles``: its first axis goal's angle.

    As :meth:`coopik.goals.Goals.measure` does, by atan2 of the cross and dot products.
    """
    for g in range(goal_frames.shape[0] - 1, -1, -1):  # backwards, so that a frame's first goal is the one kept
        e = goal_frames[g]
        frame_rotation(e, 0, fi, ff, R, Rf)
        a0 = Rf[0, 0] * axes[g, 0] + Rf[0, 1] * axes[g, 1] + Rf[0, 2] * axes[g, 2]
        a1 = Rf[1, 0] * axes[g, 0] + Rf[1, 1] * axes[g, 1] + Rf[1, 2] * axes[g, 2]
        a2 = Rf[2, 0] * axes[g, 0] + Rf[2, 1] * axes[g, 1] + Rf[2, 2] * axes[g, 2]
        b0, b1, b2 = directions[g, 0], directions[g, 1], directions[g, 2]
        cx, cy, cz = a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0
        angles[e] = math.atan2(math.sqrt(cx * cx + cy * cy + cz * cz), a0 * b0 + a1 * b1 + a2 * b2)


def takes(goals: Goals) -> bool:
    """Whether the compiled call measures ``goals``: axis goals and clearance, not full rotations or a moving held object."""
    return goals.rotations is None and not goals.moves_object


def goal_checked_point(
    robot: CooperativeRobot,
    target: np.ndarray,
    relative: np.ndarray,
    x_prev: np.ndarray,
    goals: Goals,
    kernel: LocalKernel,
    angle_tolerance: float,  # [rad]
    seed: int,
) -> tuple | None:
    """One warm solve with ``goals`` (lm's weighted goals, :func:`takes`), compiled, measured and judged.

    Returns:
        :func:`local_goal_checked`'s answer after its status, ``(out, reached, found, evaluations,
        starts, motion, max_step, fun)``, or None where an input value is wrong (nothing was
        solved: the caller's checks say what).
    """
    cache = cache_for(robot, "local_goal_checked")
    hit = cache.get(id(kernel))
    if hit is None or hit[0] is not kernel:
        rows = np.ascontiguousarray(goals.goal_rows(0))
        axes = np.ascontiguousarray(goals.axes, dtype=float)
        directions = np.ascontiguousarray(goals.directions[0], dtype=float)
        cache.clear()  # one bound problem at a time is the common case: keep its arrays only
        hit = cache[id(kernel)] = (kernel, specialised(kernel), rows, axes, directions, robot.reach())
    _, compiled, rows, axes, directions, reach = hit
    # a numba Dispatcher's __call__ is typed with fewer parameters than the kernel it compiles
    status, *answer = local_goal_checked(  # type: ignore[call-arg]
        target, relative, x_prev, *robot.tree_arrays, *compiled, rows, axes, directions, angle_tolerance,  # type: ignore[misc]
        goals.clearance, seed, robot.lower, robot.upper, reach,
    )  # fmt: skip
    return None if status != CHECKED else tuple(answer)


def found_solution(
    robot: CooperativeRobot,
    goals: Goals | None,
    out: np.ndarray,
    evaluations: int,
    starts: int,
    motion: float,
    max_step: float,
    fun: float,
    elapsed: float,  # [s]
) -> IKSolution:
    """The :class:`IKSolution` of an answer a compiled call found and measured.

    ``out``: x (D,) then its position errors (n_ee,) [m] and, with ``goals``, its orientation
    errors (n_ee,) [rad] and clearance [m] (:func:`local_goal_checked`; ``local_checked``
    without goals).
    """
    D, n = robot.dof, robot.n_ee
    return IKSolution(
        x=out[:D],
        errors=out[D : D + n],
        motion=motion,
        max_step=max_step,
        found=True,
        in_bounds=True,
        fun=fun,
        generations=0,
        evaluations=evaluations,
        time=elapsed,
        phase="local" if starts <= 1 else "restart",
        orientation_errors=None if goals is None or goals.targets is None else out[D + n : D + 2 * n],
        clearance=None if goals is None or goals.collision is None else float(out[D + 2 * n]),
    )
