"""Batched forward kinematics compiled with numba from a :class:`KinematicTree`.

One pass over the joints per configuration, in Pinocchio's order (a parent always comes
before its children), composing world placements ``oMi = oMparent * jointPlacement * motion(q)``.
The Pinocchio backend is the reference these kernels are tested against.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["fk_positions", "fk_placements", "world_placements"]


@njit(cache=True, nogil=True)
def _rotate_columns(R, j, a, b, c, s):
    # R[j][:, a], R[j][:, b] <- (c col_a + s col_b, -s col_a + c col_b): right-multiplying by an
    # elementary rotation about the third axis touches two columns only.
    for r in range(3):
        va = R[j, r, a]
        vb = R[j, r, b]
        R[j, r, a] = c * va + s * vb
        R[j, r, b] = c * vb - s * va


@njit(cache=True, nogil=True)
def world_placements(x, parent, kind, x_index, R0, p0, axis, plain, spin, positions_only, R, P):
    """Fill ``R`` (nj, 3, 3) and ``P`` (nj, 3) with every joint's world placement for ``x``.

    With ``positions_only`` the rotation of ``spin`` joints is skipped: it cannot move a frame
    that lies on the joint's axis, so the end-effector positions stay exact.
    """
    for j in range(parent.shape[0]):
        q = x[x_index[j]]
        par = parent[j]
        # A = oM(parent) * jointPlacement, written straight into R[j], P[j]
        if par < 0:
            for r in range(3):
                for k in range(3):
                    R[j, r, k] = R0[j, r, k]
                P[j, r] = p0[j, r]
        else:
            for r in range(3):
                if plain[j]:
                    for k in range(3):
                        R[j, r, k] = R[par, r, k]
                else:
                    for k in range(3):
                        R[j, r, k] = R[par, r, 0] * R0[j, 0, k] + R[par, r, 1] * R0[j, 1, k] + R[par, r, 2] * R0[j, 2, k]
                P[j, r] = P[par, r] + R[par, r, 0] * p0[j, 0] + R[par, r, 1] * p0[j, 1] + R[par, r, 2] * p0[j, 2]
        kd = kind[j]
        if kd == 0:  # prismatic: p += A axis q
            for r in range(3):
                P[j, r] += q * (R[j, r, 0] * axis[j, 0] + R[j, r, 1] * axis[j, 1] + R[j, r, 2] * axis[j, 2])
            continue
        if positions_only and spin[j]:
            continue
        c = math.cos(q)
        s = math.sin(q)
        if kd == 3:
            _rotate_columns(R, j, 0, 1, c, s)
        elif kd == 1:
            _rotate_columns(R, j, 1, 2, c, s)
        elif kd == 2:
            _rotate_columns(R, j, 2, 0, c, s)
        else:  # Rodrigues: A (I + s K + (1 - c) K^2)
            ux, uy, uz = axis[j, 0], axis[j, 1], axis[j, 2]
            c1 = 1.0 - c
            m00 = c + c1 * ux * ux
            m01 = c1 * ux * uy - s * uz
            m02 = c1 * ux * uz + s * uy
            m10 = c1 * uy * ux + s * uz
            m11 = c + c1 * uy * uy
            m12 = c1 * uy * uz - s * ux
            m20 = c1 * uz * ux - s * uy
            m21 = c1 * uz * uy + s * ux
            m22 = c + c1 * uz * uz
            for r in range(3):
                a0, a1, a2 = R[j, r, 0], R[j, r, 1], R[j, r, 2]
                R[j, r, 0] = a0 * m00 + a1 * m10 + a2 * m20
                R[j, r, 1] = a0 * m01 + a1 * m11 + a2 * m21
                R[j, r, 2] = a0 * m02 + a1 * m12 + a2 * m22


@njit(cache=True, nogil=True)
def frame_position(k, ee_joint, ee_p, R, P, out):
    """Write end-effector frame ``k``'s world position into ``out`` (3,)."""
    j = ee_joint[k]
    if j < 0:
        for a in range(3):
            out[a] = ee_p[k, a]
        return
    for a in range(3):
        out[a] = P[j, a] + R[j, a, 0] * ee_p[k, 0] + R[j, a, 1] * ee_p[k, 1] + R[j, a, 2] * ee_p[k, 2]


@njit(cache=True, nogil=True)
def fk_positions(X, parent, kind, x_index, R0, p0, axis, plain, spin, ee_joint, ee_R, ee_p):
    """End-effector positions (N, n_ee, 3) [m] of a population X (N, D)."""
    N = X.shape[0]
    nj = parent.shape[0]
    n_ee = ee_joint.shape[0]
    out = np.empty((N, n_ee, 3))
    R = np.empty((nj, 3, 3))
    P = np.empty((nj, 3))
    for n in range(N):
        world_placements(X[n], parent, kind, x_index, R0, p0, axis, plain, spin, True, R, P)
        for k in range(n_ee):
            frame_position(k, ee_joint, ee_p, R, P, out[n, k])
    return out


@njit(cache=True, nogil=True)
def fk_placements(X, parent, kind, x_index, R0, p0, axis, plain, spin, ee_joint, ee_R, ee_p):
    """End-effector positions (N, n_ee, 3) [m] and rotations (N, n_ee, 3, 3) of X (N, D)."""
    N = X.shape[0]
    nj = parent.shape[0]
    n_ee = ee_joint.shape[0]
    pos = np.empty((N, n_ee, 3))
    rot = np.empty((N, n_ee, 3, 3))
    R = np.empty((nj, 3, 3))
    P = np.empty((nj, 3))
    for n in range(N):
        world_placements(X[n], parent, kind, x_index, R0, p0, axis, plain, spin, False, R, P)
        for k in range(n_ee):
            frame_position(k, ee_joint, ee_p, R, P, pos[n, k])
            j = ee_joint[k]
            for a in range(3):
                for b in range(3):
                    if j < 0:
                        rot[n, k, a, b] = ee_R[k, a, b]
                    else:
                        rot[n, k, a, b] = (
                            R[j, a, 0] * ee_R[k, 0, b] + R[j, a, 1] * ee_R[k, 1, b] + R[j, a, 2] * ee_R[k, 2, b]
                        )
    return pos, rot
