"""The signed distance of any two collision primitives: their row format, and the pair kernel.

A primitive is a row of 15 reals in world coordinates (:meth:`coopik.model.collision.fitting.Primitive.row`),
one row of an array ``w`` (n_obj, 15) that the kernels read by index (a view of each row would
cost more than a capsule pair's arithmetic):

    capsule (a sphere: a = b):  a (3) [m], b (3) [m], radius [m], unused (8)
    box:                        centre (3) [m], rotation row by row (9), half-sides (3) [m]

Every pair kernel returns the signed distance ``d`` [m] (negative: the depth of penetration) and
writes a witness ``out`` (9): a point of the first primitive (0-2), one of the second (3-5) and
the unit normal from the first to the second (6-8), with ``d = n . (p2 - p1)``. ``d`` moves, to
first order, as ``n . (v2(p2) - v1(p1))`` (the points' velocities): the gradient the solvers use.

All distances are exact, boxes included (:mod:`~coopik.model.collision.segments`,
:mod:`~coopik.model.collision.boxes`):

- capsule-capsule and sphere-capsule: the closest points of the two segments, less the radii.
- box-capsule, box-box: the separating axis test over the axes of their Minkowski difference (box
  faces, and cross products of edge directions) decides whether they meet. If they do, the axis
  of least overlap gives the penetration depth (exact for polytopes, the segment in the capsule
  being one), and the witness is the contact of the two once the second is moved out along it,
  so that ``p2 - p1 = d n``, which the gradient needs (other support points would make a
  rotation of both look like a change of ``d``). If not, the distance is that of the segment to
  the box (:func:`segment_box`), or for two boxes the least over either box's edges of the
  edge's distance to the other box, which holds the closest points of two disjoint convex
  polytopes (vertex-face, edge-edge; a face-face or edge-face contact also has such a pair).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from coopik.model.collision.boxes import box_box, box_capsule, point_box, segment_box
from coopik.model.collision.segments import capsule_capsule, segment_segment

__all__ = [
    "CAPSULE",
    "BOX",
    "segment_segment",
    "point_box",
    "segment_box",
    "capsule_capsule",
    "box_capsule",
    "box_box",
    "pair_distance",
]

CAPSULE = 0  # a segment swept by a ball (a sphere when both ends coincide)
BOX = 1


@njit(cache=True, nogil=True)
def pair_distance(kinds, w, i, j, out, cutoff=np.inf):
    """Signed distance [m] of primitives ``w[i]`` and ``w[j]`` (``kinds``: CAPSULE or BOX per row); witness into ``out``.

    Box pairs return a bound of at least ``cutoff`` [m] as soon as they find one (``out`` then untouched).
    """
    if kinds[i] == CAPSULE and kinds[j] == CAPSULE:
        return capsule_capsule(w, i, j, out)
    if kinds[i] == BOX and kinds[j] == BOX:
        return box_box(w, i, j, out, cutoff)
    if kinds[i] == BOX:
        return box_capsule(w, i, j, out, cutoff)
    d = box_capsule(w, j, i, out, cutoff)
    if d >= cutoff:
        return d
    # the box came first: swap the points and turn the normal round
    for a in range(3):
        out[a], out[3 + a] = out[3 + a], out[a]
        out[6 + a] = -out[6 + a]
    return d
