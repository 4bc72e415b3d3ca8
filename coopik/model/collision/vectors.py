"""Three-vectors as tuples, for the distance kernels (no array is made per point).

Every function here is compiled inline into its callers.
"""

from __future__ import annotations

import math

from numba import njit

__all__ = ["EPS", "AXIS_EPS", "sub", "dot", "cross", "axpy", "clamp01", "perpendicular", "direction", "write_witness"]

EPS = 1e-12  # [m] below this two points are one, a segment is a point
AXIS_EPS = 1e-9  # cross products of nearly parallel directions give no axis


@njit(cache=True, nogil=True, inline="always")
def sub(a, b):
    """``a - b``."""
    return a[0] - b[0], a[1] - b[1], a[2] - b[2]


@njit(cache=True, nogil=True, inline="always")
def dot(a, b):
    """``a . b``."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(cache=True, nogil=True, inline="always")
def cross(a, b):
    """``a x b``."""
    return a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]


@njit(cache=True, nogil=True, inline="always")
def axpy(s, a, b):
    """``b + s a``."""
    return b[0] + s * a[0], b[1] + s * a[1], b[2] + s * a[2]


@njit(cache=True, nogil=True, inline="always")
def clamp01(v):
    """``v`` clamped into [0, 1]."""
    return 0.0 if v < 0.0 else (1.0 if v > 1.0 else v)


@njit(cache=True, nogil=True, inline="always")
def perpendicular(u):
    """A unit vector perpendicular to ``u`` (any, when ``u`` is zero)."""
    if abs(u[0]) <= abs(u[1]) and abs(u[0]) <= abs(u[2]):
        v = cross(u, (1.0, 0.0, 0.0))
    elif abs(u[1]) <= abs(u[2]):
        v = cross(u, (0.0, 1.0, 0.0))
    else:
        v = cross(u, (0.0, 0.0, 1.0))
    n = math.sqrt(dot(v, v))
    if n < EPS:
        return 1.0, 0.0, 0.0
    return v[0] / n, v[1] / n, v[2] / n


@njit(cache=True, nogil=True, inline="always")
def write_witness(out, p1, p2, n):
    """Write a witness: the two points and the normal into ``out`` (9)."""
    out[0], out[1], out[2] = p1
    out[3], out[4], out[5] = p2
    out[6], out[7], out[8] = n


@njit(cache=True, nogil=True, inline="always")
def direction(p, q, fallback):
    """Unit vector from ``p`` to ``q``, or ``fallback`` when they coincide."""
    e = sub(q, p)
    d = math.sqrt(dot(e, e))
    if d < EPS:
        return d, fallback
    return d, (e[0] / d, e[1] / d, e[2] / d)
