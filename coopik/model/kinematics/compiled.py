"""Batched forward kinematics compiled with numba from a :class:`KinematicTree`.

One pass over the joints, in Pinocchio's order (a parent always comes before its children),
composing world placements ``oMi = oMparent * jointPlacement * motion(q)`` for a block of
configurations at a time.
The Pinocchio backend is the reference these kernels are tested against.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, types
from numba.extending import overload

__all__ = [
    "LANES",
    "all_finite",
    "finite_in_box",
    "within_reach",
    "fk_positions",
    "block_placements",
    "placements",
    "lane_placements",
    "block_buffers",
    "frame_position",
    "frame_rotation",
]


# Configurations are processed LANES at a time, side by side: each joint's arithmetic then
# runs over independent configurations in the innermost loop, which the compiler turns into
# SIMD instructions, instead of one long chain of dependent products per configuration.
LANES = 8


@njit(cache=True, nogil=True)
def block_placements(X, n0, count, ji, jf, positions_only, R, P, c, s):
    """World placements of rows ``n0 .. n0 + count - 1`` of ``X`` (count <= LANES).

    Written into ``R`` (nj, 3, 3, LANES) and ``P`` (nj, 3, LANES); unused lanes repeat row ``n0``.
    ``ji``, ``jf``: the joints of :meth:`KinematicTree.arrays`; ``c``, ``s``: scratch (LANES,).

    With ``positions_only`` the rotation of ``spin`` joints is skipped: it cannot move a frame
    that lies on the joint's axis, so the end-effector positions stay exact. A mimic follower's
    value is ``scale * X[:, leader] + offset`` (``jf[j, 15]``, ``jf[j, 16]``).
    """
    lane_placements(LANES, X, n0, count, ji, jf, positions_only, R, P, c, s)


@njit(cache=True, nogil=True)
def placements(x, ji, jf, positions_only, R, P, c, s):
    """World placements of one configuration ``x`` (1, D): the local solvers' FK.

    Written into single-lane buffers (``R`` (nj, 3, 3, 1), ``P`` (nj, 3, 1), from
    ``block_buffers(nj, 1)``): the local solvers evaluate one configuration at a time.
    """
    lane_placements(1, x, 0, 1, ji, jf, positions_only, R, P, c, s)


def lane_placements(lanes, X, n0, count, ji, jf, positions_only, R, P, c, s):
    """The FK pass of :func:`block_placements` for ``lanes`` (a constant) lanes side by side.

    Compiled code only: numba specialises it per lane count, so the lane loops have a fixed
    trip count and vectorise (a lane count read from the buffers' shape costs 25 %).
    """
    raise TypeError("lane_placements is called from numba-compiled code only")


@overload(lane_placements, jit_options={"cache": True, "nogil": True}, inline="always")  # type: ignore[typeddict-unknown-key]  # numba's stub omits the cache option
def _lane_placements(lanes, X, n0, count, ji, jf, positions_only, R, P, c, s):
    if not isinstance(lanes, types.IntegerLiteral):
        return None
    width = lanes.literal_value

    def impl(lanes, X, n0, count, ji, jf, positions_only, R, P, c, s):
        for j in range(ji.shape[0]):
            xi = ji[j, 2]
            if ji[j, 5]:  # a mimic follower: scale * leader + offset
                sc, of = jf[j, 15], jf[j, 16]
                for k in range(width):
                    c[k] = sc * X[n0 + k if k < count else n0, xi] + of
            else:  # the joint values, for now (exactly x: no arithmetic on plain nodes)
                for k in range(width):
                    c[k] = X[n0 + k if k < count else n0, xi]
            par = ji[j, 0]
            # A = oM(parent) * jointPlacement
            if par < 0:
                for a in range(3):
                    for b in range(3):
                        for k in range(width):
                            R[j, a, b, k] = jf[j, 3 * a + b]
                    for k in range(width):
                        P[j, a, k] = jf[j, 9 + a]
            else:
                for a in range(3):
                    for k in range(width):
                        P[j, a, k] = (
                            P[par, a, k]
                            + R[par, a, 0, k] * jf[j, 9]
                            + R[par, a, 1, k] * jf[j, 10]
                            + R[par, a, 2, k] * jf[j, 11]
                        )
                    if ji[j, 3]:
                        for b in range(3):
                            for k in range(width):
                                R[j, a, b, k] = R[par, a, b, k]
                    else:
                        for b in range(3):
                            for k in range(width):
                                R[j, a, b, k] = (
                                    R[par, a, 0, k] * jf[j, b]
                                    + R[par, a, 1, k] * jf[j, 3 + b]
                                    + R[par, a, 2, k] * jf[j, 6 + b]
                                )
            kd = ji[j, 1]
            if kd == 0:  # prismatic: p += A axis q
                for a in range(3):
                    for k in range(width):
                        P[j, a, k] += c[k] * (
                            R[j, a, 0, k] * jf[j, 12] + R[j, a, 1, k] * jf[j, 13] + R[j, a, 2, k] * jf[j, 14]
                        )
                continue
            if positions_only and ji[j, 4]:
                continue
            for k in range(width):
                q = c[k]
                s[k] = math.sin(q)
                c[k] = math.cos(q)
            # about an axis of the joint frame, right-multiplying by an elementary rotation turns
            # two columns (x: 1, 2; y: 2, 0; z: 0, 1) and leaves the third
            if kd == 3:
                ia, ib = 0, 1
            elif kd == 1:
                ia, ib = 1, 2
            elif kd == 2:
                ia, ib = 2, 0
            else:
                ia, ib = -1, -1
            if ia >= 0:
                for a in range(3):
                    for k in range(width):
                        va = R[j, a, ia, k]
                        vb = R[j, a, ib, k]
                        R[j, a, ia, k] = c[k] * va + s[k] * vb
                        R[j, a, ib, k] = c[k] * vb - s[k] * va
            else:  # Rodrigues: A (I + s K + (1 - c) K^2)
                ux, uy, uz = jf[j, 12], jf[j, 13], jf[j, 14]
                for k in range(width):
                    cc, ss = c[k], s[k]
                    c1 = 1.0 - cc
                    m00, m01, m02 = cc + c1 * ux * ux, c1 * ux * uy - ss * uz, c1 * ux * uz + ss * uy
                    m10, m11, m12 = c1 * uy * ux + ss * uz, cc + c1 * uy * uy, c1 * uy * uz - ss * ux
                    m20, m21, m22 = c1 * uz * ux - ss * uy, c1 * uz * uy + ss * ux, cc + c1 * uz * uz
                    for a in range(3):
                        a0, a1, a2 = R[j, a, 0, k], R[j, a, 1, k], R[j, a, 2, k]
                        R[j, a, 0, k] = a0 * m00 + a1 * m10 + a2 * m20
                        R[j, a, 1, k] = a0 * m01 + a1 * m11 + a2 * m21
                        R[j, a, 2, k] = a0 * m02 + a1 * m12 + a2 * m22

    return impl


@njit(cache=True, nogil=True)
def frame_position(e, lane, fi, ff, R, P):
    """World position ``(x, y, z)`` [m] of end-effector frame ``e`` in ``lane`` of a block."""
    j = fi[e]
    u0, u1, u2 = ff[e, 9], ff[e, 10], ff[e, 11]
    if j < 0:
        return u0, u1, u2
    return (
        P[j, 0, lane] + R[j, 0, 0, lane] * u0 + R[j, 0, 1, lane] * u1 + R[j, 0, 2, lane] * u2,
        P[j, 1, lane] + R[j, 1, 0, lane] * u0 + R[j, 1, 1, lane] * u1 + R[j, 1, 2, lane] * u2,
        P[j, 2, lane] + R[j, 2, 0, lane] * u0 + R[j, 2, 1, lane] * u1 + R[j, 2, 2, lane] * u2,
    )


@njit(cache=True, nogil=True)
def frame_rotation(e, lane, fi, ff, R, out):
    """World rotation (3, 3) of end-effector frame ``e`` in ``lane`` of a block, into ``out``."""
    j = fi[e]
    for a in range(3):
        for b in range(3):
            if j < 0:
                out[a, b] = ff[e, 3 * a + b]
            else:
                out[a, b] = (
                    R[j, a, 0, lane] * ff[e, b] + R[j, a, 1, lane] * ff[e, 3 + b] + R[j, a, 2, lane] * ff[e, 6 + b]
                )


@njit(cache=True, nogil=True)
def finite_in_box(x, lower, upper):
    """0 if ``x`` (D,) is finite and within ``[lower, upper]``; 1 if not finite; 2 if outside."""
    outside = False
    for j in range(x.shape[0]):
        v = x[j]
        if not math.isfinite(v):
            return 1
        if v < lower[j] or v > upper[j]:
            outside = True
    return 2 if outside else 0


@njit(cache=True, nogil=True)
def within_reach(targets, reach):
    """Whether every target (n_ee, 3) [m] lies within its end-effector's reach (n_ee,) of the origin."""
    for e in range(targets.shape[0]):
        if targets[e, 0] ** 2 + targets[e, 1] ** 2 + targets[e, 2] ** 2 > reach[e] ** 2:
            return False
    return True


@njit(cache=True, nogil=True)
def all_finite(X):
    """Whether every entry of the 2-D array ``X`` is finite (no NaN, no inf)."""
    for n in range(X.shape[0]):
        for d in range(X.shape[1]):
            if not math.isfinite(X[n, d]):
                return False
    return True


@njit(cache=True, nogil=True)
def block_buffers(nj, lanes=LANES):
    """Scratch for :func:`block_placements` (or, with ``lanes = 1``, :func:`placements`).

    Returns R, P and two lane vectors.
    """
    return np.empty((nj, 3, 3, lanes)), np.empty((nj, 3, lanes)), np.empty(lanes), np.empty(lanes)


@njit(cache=True, nogil=True)
def fk_positions(X, ji, jf, fi, ff):
    """End-effector positions (N, n_ee, 3) [m] of a population X (N, D).

    The tree comes from :meth:`KinematicTree.arrays`.
    """
    N = X.shape[0]
    n_ee = fi.shape[0]
    out = np.empty((N, n_ee, 3))
    R, P, c, s = block_buffers(ji.shape[0])
    for n0 in range(0, N, LANES):
        count = min(LANES, N - n0)
        block_placements(X, n0, count, ji, jf, True, R, P, c, s)
        for lane in range(count):
            for e in range(n_ee):
                out[n0 + lane, e, 0], out[n0 + lane, e, 1], out[n0 + lane, e, 2] = frame_position(e, lane, fi, ff, R, P)
    return out
