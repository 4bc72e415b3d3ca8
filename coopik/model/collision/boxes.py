"""Signed distances of boxes to points, segments, capsules and boxes (separating axes, then features)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from coopik.model.collision.vectors import AXIS_EPS, EPS, axpy, cross, direction, dot, perpendicular, sub, write_witness

__all__ = ["point_box", "segment_box", "box_capsule", "box_box"]


@njit(cache=True, nogil=True, inline="always")
def _box(w, k):
    """Centre, the three axes (columns of the rotation) and half-sides of box row ``w[k]``."""
    c = (w[k, 0], w[k, 1], w[k, 2])
    u0 = (w[k, 3], w[k, 6], w[k, 9])
    u1 = (w[k, 4], w[k, 7], w[k, 10])
    u2 = (w[k, 5], w[k, 8], w[k, 11])
    return c, u0, u1, u2, w[k, 12], w[k, 13], w[k, 14]


@njit(cache=True, nogil=True, inline="always")
def _vertex(c, u0, u1, u2, h0, h1, h2, k):
    """Vertex ``k`` (0-7; bit i: the sign along axis i) of a box."""
    s0 = h0 if k & 1 else -h0
    s1 = h1 if k & 2 else -h1
    s2 = h2 if k & 4 else -h2
    return (
        c[0] + s0 * u0[0] + s1 * u1[0] + s2 * u2[0],
        c[1] + s0 * u0[1] + s1 * u1[1] + s2 * u2[1],
        c[2] + s0 * u0[2] + s1 * u1[2] + s2 * u2[2],
    )


@njit(cache=True, nogil=True, inline="always")
def _edge(c, u0, u1, u2, h0, h1, h2, k):
    """Edge ``k`` (0-11) of a box: 4 along each axis, as its two vertices."""
    axis = k // 4
    rest = k % 4
    lo = ((rest & 1) << ((axis + 1) % 3)) | (((rest >> 1) & 1) << ((axis + 2) % 3))
    return _vertex(c, u0, u1, u2, h0, h1, h2, lo), _vertex(c, u0, u1, u2, h0, h1, h2, lo | (1 << axis))


@njit(cache=True, nogil=True, inline="always")
def _radius(n, u0, u1, u2, h0, h1, h2):
    """Half-width of a box along the unit direction ``n``."""
    return h0 * abs(dot(n, u0)) + h1 * abs(dot(n, u1)) + h2 * abs(dot(n, u2))


@njit(cache=True, nogil=True)
def point_box(p, w, k):
    """Signed distance [m] of point ``p`` to the box row ``w[k]``, and the box's closest point.

    Inside the box the distance is minus the depth below the nearest face, the point returned
    that face's point under ``p``.
    """
    c, u0, u1, u2, h0, h1, h2 = _box(w, k)
    r = sub(p, c)
    x0, x1, x2 = dot(r, u0), dot(r, u1), dot(r, u2)
    if abs(x0) <= h0 and abs(x1) <= h1 and abs(x2) <= h2:
        g0, g1, g2 = h0 - abs(x0), h1 - abs(x1), h2 - abs(x2)
        if g0 <= g1 and g0 <= g2:
            x0, depth = math.copysign(h0, x0), g0
        elif g1 <= g2:
            x1, depth = math.copysign(h1, x1), g1
        else:
            x2, depth = math.copysign(h2, x2), g2
        dist = -depth
    else:
        x0, x1, x2 = min(max(x0, -h0), h0), min(max(x1, -h1), h1), min(max(x2, -h2), h2)
        dist = 0.0
    q = (
        c[0] + x0 * u0[0] + x1 * u1[0] + x2 * u2[0],
        c[1] + x0 * u0[1] + x1 * u1[1] + x2 * u2[1],
        c[2] + x0 * u0[2] + x1 * u1[2] + x2 * u2[2],
    )
    if dist == 0.0:
        e = sub(p, q)
        dist = math.sqrt(dot(e, e))
    return dist, q


@njit(cache=True, nogil=True, inline="always")
def _gap(n, lo_a, hi_a, lo_b, hi_b, best, bn, bsign):
    """Separation of two intervals along ``n``, kept with its orientation if it beats ``best``."""
    up = lo_b - hi_a  # the second beyond the first along +n
    down = lo_a - hi_b
    if up >= down:
        if up > best:
            return up, n, 1.0
    elif down > best:
        return down, n, -1.0
    return best, bn, bsign


@njit(cache=True, nogil=True, inline="always")
def _local(p, c, u0, u1, u2):
    """``p`` in the frame of a box (centre ``c``, axes ``u0 u1 u2``)."""
    r = sub(p, c)
    return dot(r, u0), dot(r, u1), dot(r, u2)


@njit(cache=True, nogil=True, inline="always")
def _slope(t, x0, d, h):
    """Half the derivative in ``t`` of the squared distance of ``x0 + t d`` to the box ``|x_i| <= h_i``."""
    g = 0.0
    for i in range(3):
        u = x0[i] + t * d[i]
        if u > h[i]:
            g += d[i] * (u - h[i])
        elif u < -h[i]:
            g += d[i] * (u + h[i])
    return g


@njit(cache=True, nogil=True)
def segment_box(x0, x1, h):
    """Closest points of segment ``x0 x1`` and the box ``|x_i| <= h_i``, all in the box's frame.

    The squared distance of ``x0 + t (x1 - x0)`` to the box is convex, piecewise quadratic and
    once differentiable in ``t``, its pieces bounded where the point crosses a face's plane: the
    least is where the (piecewise linear, nondecreasing) slope changes sign, bracketed between
    those crossings and found exactly on the last, linear, piece.

    Returns:
        ``(squared distance [m^2], t, the box's closest point (3-tuple))``; 0 if they meet.
    """
    d = sub(x1, x0)
    lo, glo = 0.0, _slope(0.0, x0, d, h)
    if glo >= 0.0:
        t = 0.0
    else:
        hi, ghi = 1.0, _slope(1.0, x0, d, h)
        t = -1.0
        if ghi <= 0.0:
            t = 1.0
        else:
            for i in range(3):
                if abs(d[i]) < EPS:
                    continue
                for side in range(2):
                    b = ((h[i] if side else -h[i]) - x0[i]) / d[i]
                    if lo < b < hi:
                        gb = _slope(b, x0, d, h)
                        if gb < 0.0:
                            lo, glo = b, gb
                        elif gb > 0.0:
                            hi, ghi = b, gb
                        else:
                            t = b
            if t < 0.0:
                t = lo - glo * (hi - lo) / (ghi - glo)
    x = axpy(t, d, x0)
    q = (min(max(x[0], -h[0]), h[0]), min(max(x[1], -h[1]), h[1]), min(max(x[2], -h[2]), h[2]))
    e = sub(x, q)
    return dot(e, e), t, q


@njit(cache=True, nogil=True, inline="always")
def _world(q, c, u0, u1, u2):
    """A point of a box's frame in the world."""
    return (
        c[0] + q[0] * u0[0] + q[1] * u1[0] + q[2] * u2[0],
        c[1] + q[0] * u0[1] + q[1] * u1[1] + q[2] * u2[1],
        c[2] + q[0] * u0[2] + q[1] * u1[2] + q[2] * u2[2],
    )


@njit(cache=True, nogil=True)
def box_capsule(w, i, j, out, cutoff=np.inf):
    """Signed distance [m] of a box row ``w[i]`` and a capsule row ``w[j]``; witness into ``out`` (9).

    Once the separating axes show the distance to be at least ``cutoff`` [m], that bound is
    returned instead, and ``out`` is left as it was.
    """
    c, u0, u1, u2, h0, h1, h2 = _box(w, i)
    p0, p1 = (w[j, 0], w[j, 1], w[j, 2]), (w[j, 3], w[j, 4], w[j, 5])
    r = w[j, 6]
    d = sub(p1, p0)
    length = math.sqrt(dot(d, d))
    if length < EPS:  # a sphere
        dist, q = point_box(p0, w, i)
        e = sub(p0, q)
        if dist > 0.0:
            n = (e[0] / dist, e[1] / dist, e[2] / dist) if dist > EPS else perpendicular(u0)
        else:  # inside: out through the nearest face
            _, n = direction(p0, q, u0)
        write_witness(out, q, axpy(-r, n, p0), n)
        return dist - r
    best, bn, bsign = -np.inf, u0, 1.0
    for k in range(6):
        if k < 3:
            n = u0 if k == 0 else (u1 if k == 1 else u2)
        else:
            if best - r >= cutoff:  # the faces alone already rule it out
                return best - r
            n = cross(d, u0 if k == 3 else (u1 if k == 4 else u2))
            nn = math.sqrt(dot(n, n))
            if nn < AXIS_EPS * length:
                continue
            n = (n[0] / nn, n[1] / nn, n[2] / nn)
        cb, rr = dot(n, c), _radius(n, u0, u1, u2, h0, h1, h2)
        s0, s1 = dot(n, p0), dot(n, p1)
        best, bn, bsign = _gap(n, cb - rr, cb + rr, min(s0, s1), max(s0, s1), best, bn, bsign)
    n = (bsign * bn[0], bsign * bn[1], bsign * bn[2])
    if best <= 0.0:  # the segment meets the box: least overlap along the best axis
        # the contact once the segment is moved out along n: the witness of the penetration
        x0, x1 = axpy(-best, n, p0), axpy(-best, n, p1)
        _, t, q = segment_box(_local(x0, c, u0, u1, u2), _local(x1, c, u0, u1, u2), (h0, h1, h2))
        write_witness(out, _world(q, c, u0, u1, u2), axpy(-r, n, axpy(t, d, p0)), n)
        return best - r
    if best - r >= cutoff:
        return best - r
    _, t, q = segment_box(_local(p0, c, u0, u1, u2), _local(p1, c, u0, u1, u2), (h0, h1, h2))
    ps = axpy(t, d, p0)
    q = _world(q, c, u0, u1, u2)
    dist, n = direction(q, ps, n)
    write_witness(out, q, axpy(-r, n, ps), n)
    return dist - r


@njit(cache=True, nogil=True)
def _box_features(ca, a0, a1, a2, g0, g1, g2, cb, b0, b1, b2, h0, h1, h2, n):
    """Closest points of two disjoint (or touching) boxes, ``n`` a separating axis from the first.

    The least over the 24 edges of either box of the edge's distance to the other box
    (:func:`segment_box`), which holds every vertex-face and edge-edge pair; an edge whose
    separation along ``n`` already exceeds the best is skipped.
    """
    top_a = dot(n, ca) + _radius(n, a0, a1, a2, g0, g1, g2)  # the boxes' extents along n
    bottom_b = dot(n, cb) - _radius(n, b0, b1, b2, h0, h1, h2)
    best2, side, edge, bt, bq = np.inf, 0, 0, 0.0, (0.0, 0.0, 0.0)
    for own in range(2):  # the edges of A against B, then those of B against A
        if own == 0:
            c, u0, u1, u2, e0, e1, e2 = ca, a0, a1, a2, g0, g1, g2
            o, v0, v1, v2, hb = cb, b0, b1, b2, (h0, h1, h2)
        else:
            c, u0, u1, u2, e0, e1, e2 = cb, b0, b1, b2, h0, h1, h2
            o, v0, v1, v2, hb = ca, a0, a1, a2, (g0, g1, g2)
        # this box in the other's frame: its edges there are the same combinations
        lc = _local(c, o, v0, v1, v2)
        l0 = (dot(u0, v0), dot(u0, v1), dot(u0, v2))
        l1 = (dot(u1, v0), dot(u1, v1), dot(u1, v2))
        l2 = (dot(u2, v0), dot(u2, v1), dot(u2, v2))
        for k in range(12):
            w0, w1 = _edge(c, u0, u1, u2, e0, e1, e2, k)
            sep = bottom_b - max(dot(n, w0), dot(n, w1)) if own == 0 else min(dot(n, w0), dot(n, w1)) - top_a
            if sep > 0.0 and sep * sep >= best2:
                continue
            x0, x1 = _edge(lc, l0, l1, l2, e0, e1, e2, k)
            d2, t, q = segment_box(x0, x1, hb)
            if d2 < best2:
                best2, side, edge, bt, bq = d2, own, k, t, q
    if side == 0:
        w0, w1 = _edge(ca, a0, a1, a2, g0, g1, g2, edge)
        return axpy(bt, sub(w1, w0), w0), _world(bq, cb, b0, b1, b2)
    w0, w1 = _edge(cb, b0, b1, b2, h0, h1, h2, edge)
    return _world(bq, ca, a0, a1, a2), axpy(bt, sub(w1, w0), w0)


@njit(cache=True, nogil=True)
def box_box(w, i, j, out, cutoff=np.inf):
    """Signed distance [m] of box rows ``w[i]``, ``w[j]``; witness into ``out`` (9); ``cutoff`` as in :func:`box_capsule`.

    Disjoint boxes: their closest points (:func:`_box_features`). Overlapping ones: the contact
    points once the second is moved out along the axis of least overlap, moved back.
    """
    ca, a0, a1, a2, g0, g1, g2 = _box(w, i)
    cb, b0, b1, b2, h0, h1, h2 = _box(w, j)
    best, bn, bsign = -np.inf, a0, 1.0
    for k in range(15):
        if k < 3:
            n = a0 if k == 0 else (a1 if k == 1 else a2)
        elif k < 6:
            n = b0 if k == 3 else (b1 if k == 4 else b2)
        else:
            if best >= cutoff:  # the faces alone already rule it out
                return best
            ia, ib = (k - 6) // 3, (k - 6) % 3
            n = cross(a0 if ia == 0 else (a1 if ia == 1 else a2), b0 if ib == 0 else (b1 if ib == 1 else b2))
            nn = math.sqrt(dot(n, n))
            if nn < AXIS_EPS:
                continue
            n = (n[0] / nn, n[1] / nn, n[2] / nn)
        pa, ra = dot(n, ca), _radius(n, a0, a1, a2, g0, g1, g2)
        pb, rb = dot(n, cb), _radius(n, b0, b1, b2, h0, h1, h2)
        best, bn, bsign = _gap(n, pa - ra, pa + ra, pb - rb, pb + rb, best, bn, bsign)
    n = (bsign * bn[0], bsign * bn[1], bsign * bn[2])
    if best <= 0.0:
        pa, pb = _box_features(ca, a0, a1, a2, g0, g1, g2, axpy(-best, n, cb), b0, b1, b2, h0, h1, h2, n)
        write_witness(out, pa, axpy(best, n, pb), n)
        return best
    if best >= cutoff:
        return best
    pa, pb = _box_features(ca, a0, a1, a2, g0, g1, g2, cb, b0, b1, b2, h0, h1, h2, n)
    dist, m = direction(pa, pb, n)
    write_witness(out, pa, pb, m)
    return dist
