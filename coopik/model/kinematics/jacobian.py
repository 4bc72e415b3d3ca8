"""End-effector placements and Jacobians compiled with numba from the same tree and FK pass as the positions.

For end-effector frame e at world position p, every joint j on its chain (walked from the
frame's joint up to the root) with world axis a_j (its axis rotated by the joint's world
rotation) and world origin o_j contributes one column, in Pinocchio's
``LOCAL_WORLD_ALIGNED`` convention (the frame origin's velocity and the frame's angular
velocity, both in world axes):

    revolute:   J_v = a_j x (p - o_j),   J_w = a_j
    prismatic:  J_v = a_j,               J_w = 0

A joint's axis is fixed in its own frame, so the rotation by its own angle leaves a_j
unchanged: the columns need the placements after the motion, which the FK pass computes.
A mimic follower (``q_f = m q_l + o``) adds ``m`` times its column to its leader's: the
columns are per decision variable, and followers are none.
``pin.computeFrameJacobian`` (times ``CooperativeRobot.tangent_map``) is the reference these
kernels are tested against.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from coopik.model.kinematics.compiled import LANES, block_buffers, block_placements, frame_position, frame_rotation

__all__ = ["frame_jacobian", "fk_frames", "fk_placements", "fk_jacobians"]


@njit(cache=True, nogil=True)
def frame_jacobian(e, lane, ji, jf, fi, ff, R, P, J):
    """The Jacobian of end-effector frame ``e`` in ``lane`` of placement buffers into ``J``.

    Args:
        e: the end-effector index.
        lane: the lane of ``R``/``P`` (0 for single-configuration buffers).
        ji: the tree's joint integers (:class:`~coopik.model.kinematics.TreeArrays` ``joint_ints``).
        jf: the tree's joint reals (``joint_reals``).
        fi: the tree's frame integers (``frame_ints``).
        ff: the tree's frame reals (``frame_reals``).
        R: rotations from :func:`~coopik.model.kinematics.compiled.block_placements` or
            :func:`~coopik.model.kinematics.compiled.placements`.
        P: positions [m] from the same call.
        J: (6, D) output: rows 0-2 linear [m/(m or rad)], rows 3-5 angular [rad/(m or rad)];
            columns of joints off the frame's chain are zero.
    """
    J[:, :] = 0.0
    px, py, pz = frame_position(e, lane, fi, ff, R, P)
    j = fi[e]
    while j >= 0:
        xi = ji[j, 2]
        a0 = R[j, 0, 0, lane] * jf[j, 12] + R[j, 0, 1, lane] * jf[j, 13] + R[j, 0, 2, lane] * jf[j, 14]
        a1 = R[j, 1, 0, lane] * jf[j, 12] + R[j, 1, 1, lane] * jf[j, 13] + R[j, 1, 2, lane] * jf[j, 14]
        a2 = R[j, 2, 0, lane] * jf[j, 12] + R[j, 2, 1, lane] * jf[j, 13] + R[j, 2, 2, lane] * jf[j, 14]
        if ji[j, 5]:  # a mimic follower moves by scale per unit of its leader
            sc = jf[j, 15]
            a0, a1, a2 = sc * a0, sc * a1, sc * a2
        # accumulate: a leader's column also gathers its followers' on the same chain
        if ji[j, 1] == 0:  # prismatic
            J[0, xi] += a0
            J[1, xi] += a1
            J[2, xi] += a2
        else:
            dx, dy, dz = px - P[j, 0, lane], py - P[j, 1, lane], pz - P[j, 2, lane]
            J[0, xi] += a1 * dz - a2 * dy
            J[1, xi] += a2 * dx - a0 * dz
            J[2, xi] += a0 * dy - a1 * dx
            J[3, xi] += a0
            J[4, xi] += a1
            J[5, xi] += a2
        j = ji[j, 0]


@njit(cache=True, nogil=True)
def fk_frames(X, ji, jf, fi, ff, jacobians):
    """Positions, rotations and, if asked, Jacobians of the end-effector frames for X (N, D).

    Positions (N, n_ee, 3) [m], rotations (N, n_ee, 3, 3) and, with ``jacobians`` (else an
    empty array), the Jacobians (N, n_ee, 6, D).
    """
    N, D = X.shape
    n_ee = fi.shape[0]
    pos = np.empty((N, n_ee, 3))
    rot = np.empty((N, n_ee, 3, 3))
    jac = np.empty((N if jacobians else 0, n_ee, 6, D))
    R, P, c, s = block_buffers(ji.shape[0])
    for n0 in range(0, N, LANES):
        count = min(LANES, N - n0)
        block_placements(X, n0, count, ji, jf, False, R, P, c, s)
        for lane in range(count):
            n = n0 + lane
            for e in range(n_ee):
                pos[n, e, 0], pos[n, e, 1], pos[n, e, 2] = frame_position(e, lane, fi, ff, R, P)
                frame_rotation(e, lane, fi, ff, R, rot[n, e])
                if jacobians:
                    frame_jacobian(e, lane, ji, jf, fi, ff, R, P, jac[n, e])
    return pos, rot, jac


@njit(cache=True, nogil=True)
def fk_placements(X, ji, jf, fi, ff):
    """End-effector positions (N, n_ee, 3) [m] and rotations (N, n_ee, 3, 3) of X (N, D)."""
    pos, rot, _ = fk_frames(X, ji, jf, fi, ff, False)
    return pos, rot


@njit(cache=True, nogil=True)
def fk_jacobians(X, ji, jf, fi, ff):
    """Positions (N, n_ee, 3) [m], rotations (N, n_ee, 3, 3) and Jacobians (N, n_ee, 6, D) of X (N, D)."""
    return fk_frames(X, ji, jf, fi, ff, True)
