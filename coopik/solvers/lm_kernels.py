"""The compiled kernels of the local solver: a bounded, lexicographic Levenberg-Marquardt.

The residual stacks every end-effector's position error, ``r = p* - p(x)`` (3 n_ee,), with
the Jacobian ``J = dp/dx`` (3 n_ee, D), then a row triple per axis goal and, with collision
avoidance, one clearance row (:mod:`coopik.solvers.lm_loops`); "every error below the
tolerance" is over the triples and that row. One start runs two phases:

1. **reach**: damped minimum-norm steps ``dx = J^T (J J^T + lam I)^-1 r`` with
   ``lam = mu * c * |r|^2 + lam_floor`` (``mu`` x10 after a rejected step, /10 down to 1 after
   an accepted one), until every ``|r_k|`` is below the tolerance. Near the target the steps
   are Gauss-Newton; far from it they are damped, which keeps cold starts out of joint-limit
   local minima.
2. **refine**: least motion from ``x_prev`` with the error kept below the tolerance: a step
   ``dx = z + J^+ (r - J z)`` with ``z = x_prev - x`` (the null-space pull toward ``x_prev``,
   projected with a near-exact pseudo-inverse), accepted by a filter (error below the
   tolerance and less motion), for at most ``refine_iterations`` steps.

Bounds are an active set, never clipping: the variable that would leave its box first along
a step is fixed on its bound, its column moves to the right-hand side and the rest is solved
again, so every iterate lies inside ``[lower + margin, upper - margin]``. A start that stalls
(iteration budget, damping blow-up, no progress) is followed by restarts: the first ones
perturb ``x_prev`` by growing amounts, so that a rescue during path tracking stays near the
previous configuration, the rest are uniform in the bounds.

The solver is an ask/tell state machine, like the population algorithms: ``ask`` gives the
next configuration to evaluate and ``tell`` takes its residual and Jacobian. The compiled
driver (:mod:`coopik.solvers.lm_loops`) evaluates them with the compiled kinematics, the Python
driver with Pinocchio (for models the compiled kinematics does not cover): one algorithm, two
backends.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

__all__ = [
    "LocalKernel",
    "PLAIN_FIELDS",
    "INIT",
    "REACH",
    "REFINE",
    "DONE",
    "local_state",
    "reset_state",
    "local_start",
    "local_done",
    "local_ask",
    "local_tell",
    "local_result",
]

# phases of one solve (state ints[0])
INIT, REACH, REFINE, DONE, CORRECT = 0, 1, 2, 3, 4

# layout of the state's int64 array
_PHASE, _ITER, _EVALS, _STARTS, _STEPS, _SEEDED, _FOUND, _CORRECTIONS = range(8)
# layout of the state's float64 array
_MU, _RR, _MAXE, _MOTION, _BEST_MAXE, _TRIAL_MAXE = range(6)

_LAMBDA_FLOOR = 1e-12  # keeps J J^T + lam I positive definite at an exact solution
_PROJECTOR_LAMBDA = 1e-10  # the refine step's near-exact pseudo-inverse
_MU_MAX = 1e10  # damping multiplier past which a start counts as stalled
_MIN_STEP = 1e-14  # [m or rad] an accepted step below this means no progress
_MIN_GAIN = 1e-6  # relative motion gain below which the refine phase stops (a millionth of the motion)
_MAX_CORRECTIONS = 3  # Gauss-Newton steps that bring a refine trial back onto the targets
PLAIN_FIELDS = 10  # LocalKernel fields before the goals': what a solve without goals passes


class LocalKernel(NamedTuple):
    """What the local solver's kernels need, besides the point's targets and ``x_prev``."""

    lower: np.ndarray  # (D,) lower bounds plus the margin [m or rad] (-inf: unbounded)
    upper: np.ndarray  # (D,) upper bounds minus the margin [m or rad] (+inf: unbounded)
    span: np.ndarray  # (D,) each variable's range for restarts: upper - lower, or a default where unbounded
    tolerance: float  # every end-effector error below this counts as reached [m]
    max_iterations: int  # reach steps per start
    refine_iterations: int  # least-motion steps after reaching
    restarts: int  # starts after the first (0: none)
    near_restarts: int  # how many of them perturb x_prev (the rest are uniform in the bounds)
    near_scale: float  # first perturbation, as a share of each variable's range (doubled per restart)
    damping: float  # c in lam = mu c |r|^2 + floor
    # the goals (PLAIN_FIELDS counts the fields before them)
    goal_frames: np.ndarray  # (G,) int64: the end-effector of each axis goal (rows n_ee.. of the targets)
    goal_axes: np.ndarray  # (G, 3) the tool axis of each goal in its end-effector frame, times its weight
    obj_ints: np.ndarray  # (n_obj, 2) int64 collision objects: kind, node (coopik.model.collision.CollisionArrays)
    obj_reals: np.ndarray  # (n_obj, 15) each object's primitive in its node's frame [m]
    pairs: np.ndarray  # (n_pairs, 2) int64 the checked pairs (none: no clearance row)
    clearance: float  # [m] the clearance row's target: max(0, clearance - d_min) is driven to 0


@njit(cache=True, nogil=True)
def local_state(D, m, x_start):
    """A fresh state for a problem of D variables and m residual rows, starting at ``x_start``."""
    ints = np.zeros(8, dtype=np.int64)
    reals = np.zeros(6)
    # scratch of the step: dx, its known part w (z on the free set, the fixed ones' steps to their
    # bounds), free flags, J J^T + lam I, y, rhs, the pull z;
    # then a refine trial being corrected back onto the targets: its x, r and J
    work = (
        np.empty(D),
        np.empty(D),
        np.zeros(D, dtype=np.bool_),
        np.empty((m, m)),
        np.empty(m),
        np.empty(m),
        np.empty(D),
        np.empty(D),
        np.empty(m),
        np.empty((m, D)),
    )
    state = (ints, reals, np.empty(D), np.empty(D), np.empty(m), np.empty((m, D)), np.empty(D), work)
    reset_state(state, x_start)
    return state


@njit(cache=True, nogil=True)
def reset_state(state, x_start):
    """Start ``state`` over at ``x_start`` (reusing its arrays: path points solve without allocating)."""
    ints, reals, x, xt, r, J, best, work = state
    for i in range(ints.shape[0]):
        ints[i] = 0
    for i in range(reals.shape[0]):
        reals[i] = 0.0
    reals[_MU] = 1.0
    reals[_BEST_MAXE] = np.inf
    _copy(x_start, xt)
    _copy(x_start, best)


@njit(cache=True, nogil=True)
def local_start(state, x_start, kernel):
    """Start ``state`` over at ``x_start``, clipped into the kernel's box."""
    reset_state(state, x_start)
    _clip_into(state[3], kernel.lower, kernel.upper)


@njit(cache=True, nogil=True)
def local_done(state):
    """Whether the solve of ``state`` has ended (reached, or every start used)."""
    return state[0][_PHASE] == DONE


@njit(cache=True, nogil=True)
def _copy(a, out):
    """``out[:] = a`` for 1-D arrays, as an explicit loop.

    numba compiles the loop to a few instructions, where a slice assignment builds views and
    checks broadcasting (a tenth of a microsecond a copy, several per iteration).
    """
    for i in range(a.shape[0]):
        out[i] = a[i]


@njit(cache=True, nogil=True)
def _zero(out):
    """``out[:] = 0.0`` (see :func:`_copy`)."""
    for i in range(out.shape[0]):
        out[i] = 0.0


@njit(cache=True, nogil=True)
def _copy2(a, out):
    """``out[:, :] = a`` for 2-D arrays (see :func:`_copy`)."""
    for i in range(a.shape[0]):
        for j in range(a.shape[1]):
            out[i, j] = a[i, j]


@njit(cache=True, nogil=True)
def _clip_into(x, lower, upper):
    for j in range(x.shape[0]):
        if x[j] < lower[j]:
            x[j] = lower[j]
        elif x[j] > upper[j]:
            x[j] = upper[j]


@njit(cache=True, nogil=True)
def _solve_spd(A, b, y):
    """Y = A^-1 b for a small symmetric positive (semi)definite A, by Cholesky in place."""
    m = b.shape[0]
    for i in range(m):
        for k in range(i + 1):
            v = A[i, k]
            for p in range(k):
                v -= A[i, p] * A[k, p]
            if i == k:
                # a rank-deficient J (a singular posture) with a tiny lam: keep the pivot positive
                A[i, i] = math.sqrt(v) if v > 1e-300 else 1e-150
            else:
                A[i, k] = v / A[k, k]
    for i in range(m):
        v = b[i]
        for p in range(i):
            v -= A[i, p] * y[p]
        y[i] = v / A[i, i]
    for i in range(m - 1, -1, -1):
        v = y[i]
        for p in range(i + 1, m):
            v -= A[p, i] * y[p]
        y[i] = v / A[i, i]


@njit(cache=True, nogil=True)
def _residual_rhs(J, r, w, rhs):
    """``rhs = r - J w``, four rows at a time.

    Each row's terms are summed in the order of one dot product (the answers are the same bit
    for bit), but four rows accumulate side by side: one row alone waits on each addition.
    """
    m, D = J.shape
    for i in range(0, m, 4):
        n = min(4, m - i)
        v0, v1, v2, v3 = r[i], r[i + 1] if n > 1 else 0.0, r[i + 2] if n > 2 else 0.0, r[i + 3] if n > 3 else 0.0
        for j in range(D):
            wj = w[j]
            if wj != 0.0:
                v0 -= J[i, j] * wj
                if n > 1:
                    v1 -= J[i + 1, j] * wj
                if n > 2:
                    v2 -= J[i + 2, j] * wj
                if n > 3:
                    v3 -= J[i + 3, j] * wj
        rhs[i] = v0
        if n > 1:
            rhs[i + 1] = v1
        if n > 2:
            rhs[i + 2] = v2
        if n > 3:
            rhs[i + 3] = v3


@njit(cache=True, nogil=True)
def _free_gram(J, free, lam, A):
    """The lower triangle of ``A = J_F J_F^T + lam I`` over the free columns, four entries at a time (see :func:`_residual_rhs`)."""
    m, D = J.shape
    for a in range(m):
        for b in range(0, a + 1, 4):
            n = min(4, a + 1 - b)
            v0 = v1 = v2 = v3 = 0.0
            for j in range(D):
                if free[j]:
                    Ja = J[a, j]
                    v0 += Ja * J[b, j]
                    if n > 1:
                        v1 += Ja * J[b + 1, j]
                    if n > 2:
                        v2 += Ja * J[b + 2, j]
                    if n > 3:
                        v3 += Ja * J[b + 3, j]
            A[a, b] = v0
            if n > 1:
                A[a, b + 1] = v1
            if n > 2:
                A[a, b + 2] = v2
            if n > 3:
                A[a, b + 3] = v3
        A[a, a] += lam


@njit(cache=True, nogil=True)
def _bounded_step(J, r, x, z, lam, lower, upper, work):
    """The bounded damped step ``dx`` over the free variables F, with an active set.

    ``dx = z + J_F^T (J_F J_F^T + lam I)^-1 (r - J z)``; the variable leaving its box first is
    fixed on its bound and the rest re-solved.

    Returns ``dx`` (a work array): ``x + dx`` lies inside ``[lower, upper]``.
    """
    dx, w, free, A, y, rhs = work[0], work[1], work[2], work[3], work[4], work[5]
    m, D = J.shape
    # w: the step's known part, z on the free variables and the fixed ones' steps to their bounds
    for j in range(D):
        free[j] = True
        w[j] = z[j]
    for _ in range(D + 1):
        _residual_rhs(J, r, w, rhs)
        _free_gram(J, free, lam, A)
        _solve_spd(A, rhs, y)
        hit, first = -1, 1.0
        for j in range(D):
            if not free[j]:
                continue
            v = w[j]
            for i in range(m):
                v += J[i, j] * y[i]
            dx[j] = v
            if x[j] + v > upper[j]:
                t = (upper[j] - x[j]) / v
            elif x[j] + v < lower[j]:
                t = (lower[j] - x[j]) / v
            else:
                continue
            if t < first:
                hit, first = j, t
        if hit < 0:
            break
        dx[hit] = (upper[hit] if dx[hit] > 0 else lower[hit]) - x[hit]
        w[hit] = dx[hit]
        free[hit] = False
    return dx


@njit(cache=True, nogil=True)
def _measure(r, xt, x_prev):
    """(|r|^2, max_k |r_k|, |xt - x_prev|) of a trial: r_k a row triple, or a single row after the triples."""
    rr = 0.0
    maxe = 0.0
    triples = r.shape[0] // 3
    for k in range(triples):
        e2 = r[3 * k] ** 2 + r[3 * k + 1] ** 2 + r[3 * k + 2] ** 2
        rr += e2
        maxe = max(maxe, math.sqrt(e2))
    for i in range(3 * triples, r.shape[0]):  # the clearance row
        rr += r[i] * r[i]
        maxe = max(maxe, abs(r[i]))
    motion = 0.0
    for j in range(xt.shape[0]):
        motion += (xt[j] - x_prev[j]) ** 2
    return rr, maxe, math.sqrt(motion)


@njit(cache=True, nogil=True)
def local_ask(state, kernel, x_prev):
    """The next configuration to evaluate (the state's trial vector).

    When the phase is :data:`DONE` after the call, the solve ended without needing it.
    """
    ints, reals, x, xt, r, J, best, work = state
    phase = ints[_PHASE]
    if phase == INIT or phase == DONE:
        return xt
    D = x.shape[0]
    pull = work[6]
    base, rb, Jb = x, r, J  # where the step starts: the accepted point, or a refine trial being corrected
    if phase == REACH:
        _zero(pull)
        lam = reals[_MU] * kernel.damping * reals[_RR] + _LAMBDA_FLOOR
    elif phase == CORRECT:
        _zero(pull)
        lam = _PROJECTOR_LAMBDA
        base, rb, Jb = work[7], work[8], work[9]
    else:
        if ints[_ITER] >= kernel.refine_iterations:
            _finish(state)
            return xt
        for j in range(D):
            pull[j] = x_prev[j] - x[j]
        lam = _PROJECTOR_LAMBDA
    dx = _bounded_step(Jb, rb, base, pull, lam, kernel.lower, kernel.upper, work)
    step = 0.0
    for j in range(D):
        xt[j] = base[j] + dx[j]
        step += dx[j] * dx[j]
    _clip_into(xt, kernel.lower, kernel.upper)  # round-off only: the active set kept the step inside
    ints[_STEPS] = 1 if math.sqrt(step) < _MIN_STEP else 0
    if phase == REFINE:
        # a pull that cannot shorten the motion is not worth a kinematics evaluation: after
        # minimum-norm steps from x_prev (path tracking) it is nearly always so
        motion = 0.0
        for j in range(D):
            motion += (xt[j] - x_prev[j]) ** 2
        if reals[_MOTION] - math.sqrt(motion) <= _MIN_GAIN * (1.0 + reals[_MOTION]):
            _finish(state)
    return xt


@njit(cache=True, nogil=True)
def _finish(state):
    """The point is reached and its motion refined: the solve is done."""
    state[0][_FOUND] = 1
    state[0][_PHASE] = DONE


@njit(cache=True, nogil=True)
def _accept(state, rt, Jt, rr, maxe, motion):
    ints, reals, x, xt, r, J, best, work = state
    _copy(xt, x)
    _copy(rt, r)
    _copy2(Jt, J)
    reals[_RR], reals[_MAXE], reals[_MOTION] = rr, maxe, motion


@njit(cache=True, nogil=True)
def _restart_or_stop(state, kernel, x_prev, seed):
    """A start ended without reaching: remember its best point, then restart or give up."""
    ints, reals, x, xt, r, J, best, work = state
    if reals[_MAXE] < reals[_BEST_MAXE]:
        reals[_BEST_MAXE] = reals[_MAXE]
        _copy(x, best)
    if ints[_STARTS] > kernel.restarts:
        ints[_PHASE] = DONE
        return
    if ints[_SEEDED] == 0:  # seeded only when a restart is needed: most points never draw
        np.random.seed(seed)
        ints[_SEEDED] = 1
    restart = ints[_STARTS] - 1  # 0-based
    D = xt.shape[0]
    if restart < kernel.near_restarts:
        scale = kernel.near_scale * 2.0**restart
        for j in range(D):
            xt[j] = x_prev[j] + scale * kernel.span[j] * np.random.standard_normal()
    else:
        for j in range(D):
            if math.isfinite(kernel.upper[j] - kernel.lower[j]):
                xt[j] = kernel.lower[j] + np.random.random() * kernel.span[j]
            else:  # unbounded: uniform over a span centred on x_prev
                xt[j] = x_prev[j] + (np.random.random() - 0.5) * kernel.span[j]
    _clip_into(xt, kernel.lower, kernel.upper)
    ints[_STARTS] += 1
    ints[_PHASE] = INIT
    reals[_MU] = 1.0


@njit(cache=True, nogil=True)
def local_tell(state, kernel, x_prev, seed, rt, Jt):
    """Take the residual ``rt`` (m,) and Jacobian ``Jt`` (m, D) of the last asked configuration."""
    ints, reals, x, xt, r, J, best, work = state
    ints[_EVALS] += 1
    rr, maxe, motion = _measure(rt, xt, x_prev)
    phase = ints[_PHASE]
    tol = kernel.tolerance
    if phase == INIT:
        _accept(state, rt, Jt, rr, maxe, motion)
        ints[_ITER] = 0
        ints[_PHASE] = REFINE if maxe < tol else REACH
        if ints[_STARTS] == 0:
            ints[_STARTS] = 1
        return
    ints[_ITER] += 1
    if phase == REACH:
        if rr < reals[_RR]:
            _accept(state, rt, Jt, rr, maxe, motion)
            reals[_MU] = max(1.0, reals[_MU] * 0.1)
            if maxe < tol:
                ints[_PHASE] = REFINE
                ints[_ITER] = 0
                return
            stalled = ints[_STEPS] == 1
        else:
            reals[_MU] *= 10.0
            stalled = reals[_MU] > _MU_MAX
        if stalled or ints[_ITER] >= kernel.max_iterations:
            _restart_or_stop(state, kernel, x_prev, seed)
        return
    # REFINE and CORRECT: the filter keeps the error below the tolerance and takes less motion only
    if maxe < tol:
        if motion < reals[_MOTION]:
            gain = reals[_MOTION] - motion
            _accept(state, rt, Jt, rr, maxe, motion)
            if gain > _MIN_GAIN * (1.0 + motion) and (ints[_STEPS] == 0 or phase == CORRECT):
                ints[_PHASE] = REFINE
                return
        _finish(state)
        return
    # a null-space step leaves a second-order error: Gauss-Newton steps from the trial bring it
    # back onto the targets before its motion is judged
    if phase == REFINE:
        ints[_CORRECTIONS] = 0
    elif maxe >= reals[_TRIAL_MAXE] or ints[_CORRECTIONS] >= _MAX_CORRECTIONS:
        _finish(state)
        return
    _copy(xt, work[7])
    _copy(rt, work[8])
    _copy2(Jt, work[9])
    reals[_TRIAL_MAXE] = maxe
    ints[_CORRECTIONS] += 1
    ints[_PHASE] = CORRECT


@njit(cache=True, nogil=True)
def local_result(state):
    """``(x, found, evaluations, starts)``: the reached point, or the start that came closest."""
    ints, reals, x, xt, r, J, best, work = state
    found = ints[_FOUND] == 1
    out = x if found else best
    return out, found, ints[_EVALS], ints[_STARTS]
