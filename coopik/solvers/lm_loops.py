"""The compiled drivers of the local solver: one point, a path, or a batch, without Python per point.

Each driver feeds the ask/tell state machine of :mod:`coopik.solvers.lm_kernels` with the
residual and Jacobian of the compiled kinematics, reusing one workspace for every point.

The axis rows and the clearance row compile only for a task that has them: a kernel from
:func:`specialised` holds ``None`` for the goals a task lacks, and numba prunes every
``... is None`` branch of an argument before it types the function, so one driver source
compiles a positions-only variant without the rows' code (the clearance row alone is most of
the compile time).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from coopik.model.collision.clearance import LANE0, lane_clearance
from coopik.model.kinematics.compiled import block_buffers, frame_position, frame_rotation, placements
from coopik.model.kinematics.jacobian import frame_jacobian
from coopik.model.kinematics.tree import TreeArrays
from coopik.solvers.kernel_clock import cycles
from coopik.solvers.lm_kernels import (
    LocalKernel,
    local_ask,
    local_done,
    local_result,
    local_start,
    local_state,
    local_tell,
)

__all__ = [
    "specialised",
    "local_residual",
    "local_run",
    "local_point",
    "local_checked",
    "local_track",
    "local_batch",
    "CHECKED",
    "BAD_TARGET",
    "BAD_RELATIVE",
    "BAD_X_PREV",
    "OUT_OF_BOUNDS",
    "OUT_OF_REACH",
]

# statuses of local_checked: the inputs a solve needs, checked in the same compiled call
CHECKED, BAD_TARGET, BAD_RELATIVE, BAD_X_PREV, OUT_OF_BOUNDS, OUT_OF_REACH = range(6)


def specialised(kernel: LocalKernel) -> LocalKernel:
    """``kernel`` as the compiled drivers take it: None for the axis goals or collision pairs it lacks.

    Each driver then compiles (once, cached) for the rows a task uses: a positions-only task
    never compiles the axis rows or the clearance row. The drivers also take a kernel with
    empty goal arrays, compiling every row.
    """
    if kernel.goal_frames is not None and kernel.goal_frames.shape[0] == 0:
        kernel = kernel._replace(goal_frames=None, goal_axes=None)  # type: ignore[arg-type]  # None: no axis rows to compile
    if kernel.pairs is not None and kernel.pairs.shape[0] == 0:
        kernel = kernel._replace(obj_ints=None, obj_reals=None, pairs=None)  # type: ignore[arg-type]  # None: no clearance row
    return kernel


@njit(cache=True, nogil=True)
def local_residual(xt, targets, tree, buffers, rt, Jt, kernel):
    """The residual and its Jacobian at ``xt``, compiled.

    Rows ``3e..3e+2`` are end-effector e's position error ``p_e* - p_e(xt)`` with ``dp_e/dx``;
    then each axis goal g (``kernel.goal_frames[g]``, ``kernel.goal_axes[g]``) adds
    ``d_g - a_g(xt)``, the world direction asked for (row ``n_ee + g`` of ``targets``) minus the
    tool axis, whose Jacobian column j is ``w_j x a_g`` (w_j: the frame's angular Jacobian); with
    collision pairs the last row is the clearance's shortfall (:func:`_clearance_row`).
    """
    _residual(xt, targets, tree, buffers, rt, Jt, kernel, kernel.goal_frames, kernel.pairs)


@njit(cache=True, nogil=True)
def _residual(xt, targets, tree, buffers, rt, Jt, kernel, goal_frames, pairs):
    """:func:`local_residual`, with the kernel's goal fields as arguments: a None one prunes its rows."""
    ji, jf, fi, ff = tree
    R, P, c, s, J6, Rf, near = buffers
    D, n_ee = xt.shape[0], fi.shape[0]
    # a spin joint turns the tool's other axes and the objects on its link, not the tool's position;
    # the flag is a constant in each call, so that the positions-only pass compiles without the branch
    if (goal_frames is None or goal_frames.shape[0] == 0) and (pairs is None or pairs.shape[0] == 0):
        placements(xt.reshape(1, D), ji, jf, True, R, P, c, s)
    else:
        placements(xt.reshape(1, D), ji, jf, False, R, P, c, s)
    for e in range(n_ee):
        px, py, pz = frame_position(e, 0, fi, ff, R, P)
        rt[3 * e] = targets[e, 0] - px
        rt[3 * e + 1] = targets[e, 1] - py
        rt[3 * e + 2] = targets[e, 2] - pz
        frame_jacobian(e, 0, ji, jf, fi, ff, R, P, J6)
        for a in range(3):
            for j in range(D):
                Jt[3 * e + a, j] = J6[a, j]
        if goal_frames is not None:
            for g in range(goal_frames.shape[0]):
                if goal_frames[g] == e:  # the frame's Jacobian is in J6 already
                    _axis_rows(g, n_ee, e, kernel.goal_axes[g], targets, fi, ff, R, J6, Rf, rt, Jt)
    if pairs is not None:
        if pairs.shape[0]:
            _clearance_row(ji, jf, R, P, near, kernel, rt, Jt)


@njit(cache=True, nogil=True)
def _clearance_row(ji, jf, R, P, near, kernel, rt, Jt):
    """The last row: ``max(0, c - d_min)`` with ``d d_min / dx`` where it is positive, else zeros.

    A one-sided (hinge) residual: it is zero, and takes no part in the step, wherever the closest
    pair keeps the clearance, so reaching every row means keeping it. ``d_min`` and its gradient
    are the closest pair's (:func:`~coopik.model.collision.clearance.lane_clearance`, from the same
    placements as the end-effectors).
    """
    world, spheres, lower, witness, scratch, g, last = near
    d, i = lane_clearance(
        LANE0,
        ji,
        jf,
        kernel.obj_ints,
        kernel.obj_reals,
        kernel.pairs,
        R,
        P,
        world,
        spheres,
        lower,
        witness,
        scratch,
        g,
        last[0],
        kernel.clearance,  # pairs farther than the row's target never enter it: the search stops there
    )
    if i >= 0:
        last[0] = i  # the next evaluation looks at this pair first: its steps are small
    row = rt.shape[0] - 1
    shortfall = kernel.clearance - d
    if shortfall > 0.0:
        rt[row] = shortfall
        for j in range(Jt.shape[1]):
            Jt[row, j] = g[j]
    else:
        rt[row] = 0.0
        for j in range(Jt.shape[1]):
            Jt[row, j] = 0.0


@njit(cache=True, nogil=True)
def _axis_rows(g, n_ee, e, axis, targets, fi, ff, R, J6, Rf, rt, Jt):
    """Rows of axis goal g on frame e: ``d_g - a_g`` and ``w_j x a_g``, with ``J6`` frame e's Jacobian."""
    frame_rotation(e, 0, fi, ff, R, Rf)
    a0 = Rf[0, 0] * axis[0] + Rf[0, 1] * axis[1] + Rf[0, 2] * axis[2]
    a1 = Rf[1, 0] * axis[0] + Rf[1, 1] * axis[1] + Rf[1, 2] * axis[2]
    a2 = Rf[2, 0] * axis[0] + Rf[2, 1] * axis[1] + Rf[2, 2] * axis[2]
    row = 3 * (n_ee + g)
    rt[row] = targets[n_ee + g, 0] - a0
    rt[row + 1] = targets[n_ee + g, 1] - a1
    rt[row + 2] = targets[n_ee + g, 2] - a2
    for j in range(J6.shape[1]):
        w0, w1, w2 = J6[3, j], J6[4, j], J6[5, j]
        Jt[row, j] = w1 * a2 - w2 * a1
        Jt[row + 1, j] = w2 * a0 - w0 * a2
        Jt[row + 2, j] = w0 * a1 - w1 * a0


@njit(cache=True, nogil=True)
def _workspace(tree, D, rows, x_start, kernel):
    """A solver state and the kinematics scratch for one point after another (no allocation per point).

    ``rows``: the targets' rows (positions, then axis goals); with collision pairs one row more.
    """
    near = _near_buffers(kernel.obj_ints, kernel.pairs, D)
    m = 3 * rows + _clearance_rows(kernel.pairs)
    R, P, c, s = block_buffers(tree[0].shape[0], 1)
    buffers = (R, P, c, s, np.empty((6, D)), np.empty((3, 3)), near)
    return local_state(D, m, x_start), buffers, np.empty(m), np.empty((m, D))


@njit(cache=True, nogil=True)
def _clearance_rows(pairs):
    """1 with collision pairs (the clearance row), else 0."""
    if pairs is None:
        return 0
    return 1 if pairs.shape[0] else 0


@njit(cache=True, nogil=True)
def _near_buffers(obj_ints, pairs, D):
    """The clearance row's scratch (:func:`_clearance_row`), or None without collision pairs."""
    if pairs is None:
        return None
    n_obj = obj_ints.shape[0]
    return (
        np.empty((n_obj, 15)),
        np.empty((n_obj, 5)),
        np.empty(pairs.shape[0]),
        np.empty(9),
        np.empty(9),
        np.empty(D),
        np.full(1, -1, dtype=np.int64),
    )


@njit(cache=True, nogil=True)
def _run(workspace, x_start, x_prev, targets, tree, kernel, seed):
    state, buffers, rt, Jt = workspace
    local_start(state, x_start, kernel)
    while not local_done(state):
        xt = local_ask(state, kernel, x_prev)
        if local_done(state):
            break
        local_residual(xt, targets, tree, buffers, rt, Jt, kernel)
        local_tell(state, kernel, x_prev, seed, rt, Jt)
    return local_result(state)


@njit(cache=True, nogil=True)
def local_run(x_start, x_prev, targets, tree, kernel, seed):
    """Solve one point from ``x_start`` with least motion from ``x_prev``, with the compiled kinematics.

    Returns:
        ``(x (D,), found, evaluations, starts)``.
    """
    workspace = _workspace(tree, x_prev.shape[0], targets.shape[0], x_start, kernel)
    return _run(workspace, x_start, x_prev, targets, tree, kernel, seed)


@njit(cache=True, nogil=True)
def _measured(workspace, x, found, x_prev, targets, tree, kernel, lower, upper):
    """``(errors (n_ee,) [m], motion, max_step, fun, found)`` of an answer ``x``, by its FK."""
    R, P, c, s = workspace[1][:4]
    ji, jf, fi, ff = tree
    placements(x.reshape(1, x.shape[0]), ji, jf, True, R, P, c, s)
    errors = np.empty(fi.shape[0])  # positions only: axis goals are measured by the caller
    for e in range(fi.shape[0]):
        px, py, pz = frame_position(e, 0, fi, ff, R, P)
        errors[e] = math.sqrt((targets[e, 0] - px) ** 2 + (targets[e, 1] - py) ** 2 + (targets[e, 2] - pz) ** 2)
    motion = 0.0
    max_step = 0.0
    for j in range(x.shape[0]):
        d = abs(x[j] - x_prev[j])
        motion += d * d
        max_step = max(max_step, d)
        if not lower[j] <= x[j] <= upper[j]:
            found = False
    fun = 0.0
    for e in range(errors.shape[0]):
        fun += 0.5 * errors[e] ** 2
        if not errors[e] < kernel.tolerance:
            found = False
    return errors, math.sqrt(motion), max_step, fun, found


@njit(cache=True, nogil=True)
def local_point(x_start, x_prev, targets, tree, kernel, seed, lower, upper):
    """:func:`local_run` and the answer's measures, in one compiled call.

    Returns:
        ``(x (D,), found, evaluations, starts, errors (n_ee,) [m], motion, max_step, fun)``: the
        errors measured by the FK of ``x``; found only if every error is below the tolerance
        and x within ``[lower, upper]`` (the robot's bounds); motion ``|x - x_prev|``, the largest
        joint step and ``|r|^2 / 2`` [m^2].
    """
    workspace = _workspace(tree, x_prev.shape[0], targets.shape[0], x_start, kernel)
    x, found, evaluations, starts = _run(workspace, x_start, x_prev, targets, tree, kernel, seed)
    x = x.copy()
    errors, motion, max_step, fun, found = _measured(workspace, x, found, x_prev, targets, tree, kernel, lower, upper)
    return x, found, evaluations, starts, errors, motion, max_step, fun


@njit(cache=True, nogil=True)
def _check_inputs(target, relative, x_prev, lower, upper, reach, targets):
    """The status of a solve's inputs, in the order the Python checks raise; fills ``targets``."""
    for a in range(3):
        if not math.isfinite(target[a]):
            return BAD_TARGET
    for i in range(relative.shape[0]):
        for a in range(3):
            if not math.isfinite(relative[i, a]):
                return BAD_RELATIVE
    for j in range(x_prev.shape[0]):
        if not math.isfinite(x_prev[j]):
            return BAD_X_PREV
    for j in range(x_prev.shape[0]):
        if not lower[j] <= x_prev[j] <= upper[j]:
            return OUT_OF_BOUNDS
    for a in range(3):
        targets[0, a] = target[a]
        for i in range(relative.shape[0]):
            targets[i + 1, a] = target[a] + relative[i, a]
    for e in range(targets.shape[0]):
        if targets[e, 0] ** 2 + targets[e, 1] ** 2 + targets[e, 2] ** 2 > reach[e] ** 2:
            return OUT_OF_REACH
    return CHECKED


@njit(cache=True, nogil=True)
def local_checked(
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
    seed,
    lower,
    upper,
    reach,
):
    """Check a warm solve's inputs and solve it from ``x_prev``, in one compiled call.

    A warm ``solve_ik`` from Python then costs little more than the solve itself: the arguments
    are arrays and numbers (call them as ``local_checked(target, relative, x_prev, *tree,
    *kernel[:PLAIN_FIELDS], seed, lower, upper, reach)``), because numba types a named tuple
    from Python far more slowly than an array. A plain solve has no goals: the kernel's goal
    fields are left out (each argument costs its typing) and are None here (:func:`specialised`).

    Args:
        target: (3,) master target [m].
        relative: (n_ee - 1, 3) p_k* - p_1* [m].
        x_prev: (D,) previous configuration, the start.
        joint_ints: the :class:`~coopik.model.kinematics.TreeArrays` fields, in order (also the next three).
        joint_reals: see ``joint_ints``.
        frame_ints: see ``joint_ints``.
        frame_reals: see ``joint_ints``.
        lower_margin: the :class:`~coopik.solvers.lm_kernels.LocalKernel` fields of a plain solve
            (the first :data:`~coopik.solvers.lm_kernels.PLAIN_FIELDS`), in order (also the next nine).
        upper_margin: see ``lower_margin``.
        span: see ``lower_margin``.
        tolerance: see ``lower_margin``.
        max_iterations: see ``lower_margin``.
        refine_iterations: see ``lower_margin``.
        restarts: see ``lower_margin``.
        near_restarts: see ``lower_margin``.
        near_scale: see ``lower_margin``.
        damping: see ``lower_margin``.
        seed: the restarts' seed.
        lower: (D,) the robot's lower bounds (the answer must lie within them).
        upper: (D,) the robot's upper bounds.
        reach: (n_ee,) each end-effector's largest distance from the world origin [m].

    Returns:
        ``(status, out, found, evaluations, starts, motion, max_step, fun)`` with ``out`` the
        answer x (D,) then its errors (n_ee,) [m]; when ``status`` is not :data:`CHECKED`
        nothing was solved, and the Python checks say what is wrong.
    """
    D, n_ee = x_prev.shape[0], reach.shape[0]
    targets = np.empty((n_ee, 3))
    status = _check_inputs(target, relative, x_prev, lower, upper, reach, targets)
    out = np.empty(D + n_ee)
    if status != CHECKED:
        return status, out, False, 0, 0, 0.0, 0.0, 0.0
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
        None,
        None,
        None,
        None,
        None,
        -math.inf,
    )
    x, found, evaluations, starts, errors, motion, max_step, fun = local_point(
        x_prev, x_prev, targets, tree, kernel, seed, lower, upper
    )
    out[:D] = x
    out[D:] = errors
    return status, out, found, evaluations, starts, motion, max_step, fun


@njit(cache=True, nogil=True)
def local_track(targets, x_prev, tree, kernel, seeds, X, evaluations, starts, cost):
    """Solve the points ``targets`` (M, n_ee, 3) in order, each from the previous solution.

    Writes the solutions into ``X`` (M, D), and per point the kinematics evaluations, the
    starts used and the CPU cycles its solve took (read back to back: they add up to the call's
    time in the kernel; all 0 on a CPU without a cycle counter); stops at the first point no
    start reaches (its closest attempt and its cost are written too).

    Returns:
        The number of points solved before the first miss (M when all were reached).
    """
    begin = cycles()
    workspace = _workspace(tree, x_prev.shape[0], targets.shape[1], x_prev, kernel)
    prev = x_prev.copy()
    for k in range(targets.shape[0]):
        x, found, evals, used = _run(workspace, prev, prev, targets[k], tree, kernel, seeds[k])
        X[k] = x
        evaluations[k] = evals
        starts[k] = used
        end = cycles()
        cost[k] = end - begin
        begin = end
        if not found:
            return k
        prev[:] = x
    return targets.shape[0]


@njit(cache=True, nogil=True)
def local_batch(targets, x_prev, tree, kernel, seeds, X, found, evaluations, starts):
    """Solve independent points: ``targets`` (N, n_ee, 3), each from its own ``x_prev`` (N, D).

    Writes the answers into ``X`` (N, D) and each point's success, kinematics evaluations and
    starts. Releases the GIL, so threads can solve slices of one batch side by side.
    """
    workspace = _workspace(tree, x_prev.shape[1], targets.shape[1], x_prev[0], kernel)
    for i in range(targets.shape[0]):
        x, ok, evals, used = _run(workspace, x_prev[i], x_prev[i], targets[i], tree, kernel, seeds[i])
        X[i] = x
        found[i] = ok
        evaluations[i] = evals
        starts[i] = used
