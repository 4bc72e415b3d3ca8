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
def world_placements(x, parent, kind, x_index, R0, B, C, p0, t, R, P):
    """Fill ``R`` (nj, 3, 3) and ``P`` (nj, 3) with every joint's world placement for ``x``."""
    M = np.empty((3, 3))
    lp = np.empty(3)
    for j in range(parent.shape[0]):
        q = x[x_index[j]]
        if kind[j] == 0:
            s = math.sin(q)
            c1 = 1.0 - math.cos(q)
            for a in range(3):
                for b in range(3):
                    M[a, b] = R0[j, a, b] + s * B[j, a, b] + c1 * C[j, a, b]
                lp[a] = p0[j, a]
        else:
            for a in range(3):
                for b in range(3):
                    M[a, b] = R0[j, a, b]
                lp[a] = p0[j, a] + t[j, a] * q
        par = parent[j]
        if par < 0:
            for a in range(3):
                for b in range(3):
                    R[j, a, b] = M[a, b]
                P[j, a] = lp[a]
        else:
            for a in range(3):
                for b in range(3):
                    R[j, a, b] = R[par, a, 0] * M[0, b] + R[par, a, 1] * M[1, b] + R[par, a, 2] * M[2, b]
                P[j, a] = P[par, a] + R[par, a, 0] * lp[0] + R[par, a, 1] * lp[1] + R[par, a, 2] * lp[2]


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
def fk_positions(X, parent, kind, x_index, R0, B, C, p0, t, ee_joint, ee_R, ee_p):
    """End-effector positions (N, n_ee, 3) [m] of a population X (N, D)."""
    N = X.shape[0]
    nj = parent.shape[0]
    n_ee = ee_joint.shape[0]
    out = np.empty((N, n_ee, 3))
    R = np.empty((nj, 3, 3))
    P = np.empty((nj, 3))
    for n in range(N):
        world_placements(X[n], parent, kind, x_index, R0, B, C, p0, t, R, P)
        for k in range(n_ee):
            frame_position(k, ee_joint, ee_p, R, P, out[n, k])
    return out


@njit(cache=True, nogil=True)
def fk_placements(X, parent, kind, x_index, R0, B, C, p0, t, ee_joint, ee_R, ee_p):
    """End-effector positions (N, n_ee, 3) [m] and rotations (N, n_ee, 3, 3) of X (N, D)."""
    N = X.shape[0]
    nj = parent.shape[0]
    n_ee = ee_joint.shape[0]
    pos = np.empty((N, n_ee, 3))
    rot = np.empty((N, n_ee, 3, 3))
    R = np.empty((nj, 3, 3))
    P = np.empty((nj, 3))
    for n in range(N):
        world_placements(X[n], parent, kind, x_index, R0, B, C, p0, t, R, P)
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
