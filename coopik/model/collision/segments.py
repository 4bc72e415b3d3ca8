"""Closest points of two segments, and the signed distance of two capsules (spheres included)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from coopik.model.collision.vectors import AXIS_EPS, EPS, axpy, clamp01, cross, dot, perpendicular, sub, write_witness

__all__ = ["segment_segment", "capsule_capsule"]


@njit(cache=True, nogil=True, inline="always")
def _try(s, t, p0, d1, q0, d2, best, bs, bt):
    """Keep ``(s, t)`` if its points are closer than ``best`` (squared distance)."""
    p = axpy(s, d1, p0)
    q = axpy(t, d2, q0)
    e = sub(p, q)
    d = dot(e, e)
    if d < best:
        return d, s, t
    return best, bs, bt


@njit(cache=True, nogil=True)
def segment_segment(p0, p1, q0, q1):
    """Closest points of segments ``p0 p1`` and ``q0 q1`` (3-tuples [m]; either may be a point).

    The squared distance of ``p0 + s (p1 - p0)`` and ``q0 + t (q1 - q0)`` is a convex quadratic in
    ``(s, t)`` on the unit square: its minimum is the unconstrained one if that lies inside, else
    the least of the four edges' minima (each a clamped 1-D minimum). All five candidates are
    evaluated from the points themselves, so a nearly singular interior solve can only lose.

    Returns:
        ``(squared distance [m^2], s, t)``.
    """
    d1 = sub(p1, p0)
    d2 = sub(q1, q0)
    r = sub(p0, q0)
    a = dot(d1, d1)
    e = dot(d2, d2)
    b = dot(d1, d2)
    c = dot(d1, r)
    f = dot(d2, r)
    big = a > EPS * EPS
    small = e > EPS * EPS
    best, bs, bt = np.inf, 0.0, 0.0
    # edges s = 0 and s = 1 (t minimises for fixed s), t = 0 and t = 1
    best, bs, bt = _try(0.0, clamp01(f / e) if small else 0.0, p0, d1, q0, d2, best, bs, bt)
    if big:
        best, bs, bt = _try(1.0, clamp01((f + b) / e) if small else 0.0, p0, d1, q0, d2, best, bs, bt)
        best, bs, bt = _try(clamp01(-c / a), 0.0, p0, d1, q0, d2, best, bs, bt)
        if small:
            best, bs, bt = _try(clamp01((b - c) / a), 1.0, p0, d1, q0, d2, best, bs, bt)
            det = a * e - b * b
            if det > 1e-14 * a * e:
                s = (b * f - c * e) / det
                t = (a * f - b * c) / det
                if 0.0 < s < 1.0 and 0.0 < t < 1.0:
                    best, bs, bt = _try(s, t, p0, d1, q0, d2, best, bs, bt)
    return best, bs, bt


@njit(cache=True, nogil=True)
def capsule_capsule(w, i, j, out):
    """Signed distance [m] of capsule rows ``w[i]``, ``w[j]`` (spheres included); witness into ``out`` (9)."""
    a0, a1 = (w[i, 0], w[i, 1], w[i, 2]), (w[i, 3], w[i, 4], w[i, 5])
    b0, b1 = (w[j, 0], w[j, 1], w[j, 2]), (w[j, 3], w[j, 4], w[j, 5])
    ra, rb = w[i, 6], w[j, 6]
    _, s, t = segment_segment(a0, a1, b0, b1)
    da, db = sub(a1, a0), sub(b1, b0)
    p = axpy(s, da, a0)
    q = axpy(t, db, b0)
    e = sub(q, p)
    d = math.sqrt(dot(e, e))
    if d >= EPS:
        n = (e[0] / d, e[1] / d, e[2] / d)
    else:  # the axes meet: their common normal, else any normal of the longer one
        n = cross(da, db)
        nn = math.sqrt(dot(n, n))
        if nn > AXIS_EPS:
            n = (n[0] / nn, n[1] / nn, n[2] / nn)
        else:
            n = perpendicular(da if dot(da, da) >= dot(db, db) else db)
    write_witness(out, axpy(ra, n, p), axpy(-rb, n, q), n)
    return d - ra - rb
