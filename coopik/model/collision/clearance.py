"""The clearance of a population: the least signed distance over the checked pairs, and its gradient.

The objects' primitives hang from the nodes of the compiled kinematic tree
(:mod:`coopik.model.kinematics.compiled`): ``obj_ints`` (n_obj, 2) holds each object's kind and node
(-1: fixed in the world), ``obj_reals`` (n_obj, 15) its row in that node's frame (in the world
for a fixed one), and ``pairs`` (n_pairs, 2) the objects of each checked pair. One FK pass
places every node; the rows are moved into the world, and the pairs are searched for the least
distance:

1. every primitive lies in a bounding sphere, so ``|c1 - c2| - radius1 - radius2`` bounds each
   pair's distance from below; one pair is evaluated first: a hint (the previous configuration's
   closest pair), or the pair whose balls held inside the primitives (the capsule's radius, the
   box's least half-side) are closest;
2. then only the pairs whose bound is below the best distance so far are evaluated
   (:func:`~coopik.model.collision.distance.pair_distance`, which gives up on a box pair as soon as
   its separating axes show it no closer than the best), a box's pairs after a second, tighter
   bound: the distance of the box to the other's bounding sphere.

The gradient of the clearance with respect to ``x`` is that of the closest pair,
``n . (J2(p2) - J1(p1))``: the witness points' Jacobians on their nodes, each joint on a node's
chain contributing ``a`` (prismatic) or ``a x (p - o)`` (revolute), as in
:mod:`coopik.model.kinematics.jacobian`. It is exact where the closest pair and its closest features
do not change, a one-sided derivative where they do.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from coopik.model.collision.distance import BOX, pair_distance, point_box
from coopik.model.kinematics.compiled import LANES, block_buffers, block_placements, placements

# lane 0 and "no hint" as int64 values, not literals, and every ceiling given: each kernel below
# then compiles once for all its callers (a literal 0 or an omitted default is a signature of its own)
LANE0 = np.int64(0)
NO_HINT = np.int64(-1)

__all__ = [
    "LANE0",
    "NO_HINT",
    "place_objects",
    "bounding_spheres",
    "closest_pair",
    "add_point_gradient",
    "lane_clearance",
    "clearances",
    "object_rows",
    "pair_distances",
    "clearance_buffers",
    "clearance_at",
    "world_clearances",
    "world_pair_distances",
]


@njit(cache=True, nogil=True)
def place_objects(lane, obj_ints, obj_reals, R, P, world):
    """The objects' rows in the world (into ``world`` (n_obj, 15)) for ``lane`` of placement buffers."""
    for k in range(obj_ints.shape[0]):
        j = obj_ints[k, 1]
        if j < 0:
            for a in range(15):
                world[k, a] = obj_reals[k, a]
            continue
        if obj_ints[k, 0] == BOX:
            for a in range(3):
                world[k, a] = (
                    P[j, a, lane]
                    + R[j, a, 0, lane] * obj_reals[k, 0]
                    + R[j, a, 1, lane] * obj_reals[k, 1]
                    + R[j, a, 2, lane] * obj_reals[k, 2]
                )
                for b in range(3):
                    world[k, 3 + 3 * a + b] = (
                        R[j, a, 0, lane] * obj_reals[k, 3 + b]
                        + R[j, a, 1, lane] * obj_reals[k, 6 + b]
                        + R[j, a, 2, lane] * obj_reals[k, 9 + b]
                    )
            for a in range(12, 15):
                world[k, a] = obj_reals[k, a]
        else:
            for o in range(0, 6, 3):
                for a in range(3):
                    world[k, o + a] = (
                        P[j, a, lane]
                        + R[j, a, 0, lane] * obj_reals[k, o]
                        + R[j, a, 1, lane] * obj_reals[k, o + 1]
                        + R[j, a, 2, lane] * obj_reals[k, o + 2]
                    )
            world[k, 6] = obj_reals[k, 6]


@njit(cache=True, nogil=True)
def bounding_spheres(kinds, w, spheres):
    """Per object, into ``spheres`` (n_obj, 5): a centre and two radii about it [m].

    Columns 0-2 the centre, 3 the radius of a sphere that holds the object, 4 that of a ball the
    object holds.
    """
    for k in range(w.shape[0]):
        if kinds[k] == BOX:
            spheres[k, 0], spheres[k, 1], spheres[k, 2] = w[k, 0], w[k, 1], w[k, 2]
            spheres[k, 3] = math.sqrt(w[k, 12] ** 2 + w[k, 13] ** 2 + w[k, 14] ** 2)
            spheres[k, 4] = min(w[k, 12], min(w[k, 13], w[k, 14]))
        else:
            spheres[k, 0] = 0.5 * (w[k, 0] + w[k, 3])
            spheres[k, 1] = 0.5 * (w[k, 1] + w[k, 4])
            spheres[k, 2] = 0.5 * (w[k, 2] + w[k, 5])
            length = math.sqrt((w[k, 3] - w[k, 0]) ** 2 + (w[k, 4] - w[k, 1]) ** 2 + (w[k, 5] - w[k, 2]) ** 2)
            spheres[k, 3] = 0.5 * length + w[k, 6]
            spheres[k, 4] = w[k, 6]


@njit(cache=True, nogil=True)
def closest_pair(kinds, world, spheres, pairs, lower, witness, scratch, hint, ceiling=math.inf):
    """The least signed distance [m] over ``pairs`` and its pair's index (-1 if there are none).

    ``hint``: the pair to evaluate first (the last call's closest, for a solver's next step), or
    -1 to start from the pair whose balls held inside are closest. ``lower`` (n_pairs,) is
    scratch for the pairs' lower bounds; the closest pair's witness goes into ``witness`` (9),
    ``scratch`` (9) holds the others'. See the module's two steps.

    ``ceiling`` [m]: only distances below it are looked for (a solver's clearance row needs
    nothing farther); when no pair is closer, ``(ceiling, -1)`` is returned, and most pairs fall
    to their bounds without being evaluated.
    """
    if pairs.shape[0] == 0:
        return np.inf, -1
    bounding_spheres(kinds, world, spheres)
    first, least = hint, np.inf
    for i in range(pairs.shape[0]):
        a, b = pairs[i, 0], pairs[i, 1]
        centres = math.sqrt(
            (spheres[a, 0] - spheres[b, 0]) ** 2
            + (spheres[a, 1] - spheres[b, 1]) ** 2
            + (spheres[a, 2] - spheres[b, 2]) ** 2
        )
        lower[i] = centres - spheres[a, 3] - spheres[b, 3]
        if hint < 0 and centres - spheres[a, 4] - spheres[b, 4] < least:
            first, least = i, centres - spheres[a, 4] - spheres[b, 4]
    if first >= pairs.shape[0]:
        first = 0
    if lower[first] < ceiling:
        best = pair_distance(kinds, world, pairs[first, 0], pairs[first, 1], witness, math.inf)
        index = first
    else:
        best, index = math.inf, -1
    if best >= ceiling:
        best, index = ceiling, -1
    for i in range(pairs.shape[0]):
        if lower[i] >= best or i == first:
            continue
        a, b = pairs[i, 0], pairs[i, 1]
        if kinds[a] == BOX and _box_bound(world, a, spheres, b) >= best:
            continue
        if kinds[b] == BOX and _box_bound(world, b, spheres, a) >= best:
            continue
        d = pair_distance(kinds, world, a, b, scratch, best)
        if d < best:
            best, index = d, i
            witness[:] = scratch
    return best, index


@njit(cache=True, nogil=True, inline="always")
def _box_bound(world, box, spheres, other):
    """A lower bound [m] of the distance of box ``box`` and object ``other``: to its bounding sphere."""
    d, _ = point_box((spheres[other, 0], spheres[other, 1], spheres[other, 2]), world, box)
    return d - spheres[other, 3]


@njit(cache=True, nogil=True)
def add_point_gradient(g, sign, w, o, node, lane, ji, jf, R, P):
    """Add ``sign * n . J(p)`` to ``g`` (D,): ``p = w[o:o+3]`` moving with ``node``, ``n = w[6:9]``."""
    px, py, pz = w[o], w[o + 1], w[o + 2]
    nx, ny, nz = w[6], w[7], w[8]
    j = node
    while j >= 0:
        a0 = R[j, 0, 0, lane] * jf[j, 12] + R[j, 0, 1, lane] * jf[j, 13] + R[j, 0, 2, lane] * jf[j, 14]
        a1 = R[j, 1, 0, lane] * jf[j, 12] + R[j, 1, 1, lane] * jf[j, 13] + R[j, 1, 2, lane] * jf[j, 14]
        a2 = R[j, 2, 0, lane] * jf[j, 12] + R[j, 2, 1, lane] * jf[j, 13] + R[j, 2, 2, lane] * jf[j, 14]
        scale = sign * (jf[j, 15] if ji[j, 5] else 1.0)
        if ji[j, 1] == 0:  # prismatic
            g[ji[j, 2]] += scale * (nx * a0 + ny * a1 + nz * a2)
        else:  # n . (a x (p - o)) = a . ((p - o) x n)
            dx, dy, dz = px - P[j, 0, lane], py - P[j, 1, lane], pz - P[j, 2, lane]
            g[ji[j, 2]] += scale * (a0 * (dy * nz - dz * ny) + a1 * (dz * nx - dx * nz) + a2 * (dx * ny - dy * nx))
        j = ji[j, 0]


@njit(cache=True, nogil=True)
def lane_clearance(
    lane, ji, jf, obj_ints, obj_reals, pairs, R, P, world, spheres, lower, witness, scratch, g, hint, ceiling=math.inf
):
    """Clearance and closest pair of one placed lane; the gradient into ``g`` if it is not empty.

    ``ceiling``: as :func:`closest_pair` (no pair below it: ``(ceiling, -1)`` and a zero gradient).
    """
    place_objects(lane, obj_ints, obj_reals, R, P, world)
    d, i = closest_pair(obj_ints[:, 0], world, spheres, pairs, lower, witness, scratch, hint, ceiling)
    if g.shape[0]:
        g[:] = 0.0
        if i >= 0:
            add_point_gradient(g, 1.0, witness, 3, obj_ints[pairs[i, 1], 1], lane, ji, jf, R, P)
            add_point_gradient(g, -1.0, witness, 0, obj_ints[pairs[i, 0], 1], lane, ji, jf, R, P)
    return d, i


@njit(cache=True, nogil=True)
def clearances(X, ji, jf, obj_ints, obj_reals, pairs, gradients):
    """Clearance (N,) [m], closest pair (N,) and, with ``gradients``, d clearance / dx (N, D) of X (N, D).

    ``ji``, ``jf``: the tree's joint arrays (:class:`~coopik.model.kinematics.TreeArrays`); without
    ``gradients`` the gradient array is empty. No pairs: clearance inf, pair -1.
    """
    N, D = X.shape
    n_obj = obj_ints.shape[0]
    dist = np.empty(N)
    index = np.empty(N, dtype=np.int64)
    grad = np.zeros((N if gradients else 0, D))
    R, P, c, s = block_buffers(ji.shape[0])
    world, spheres = np.empty((n_obj, 15)), np.empty((n_obj, 5))
    lower, witness, scratch = np.empty(pairs.shape[0]), np.empty(9), np.empty(9)
    none = np.empty(0)
    hint = -1  # neighbours in a population often share their closest pair
    for n0 in range(0, N, LANES):
        count = min(LANES, N - n0)
        block_placements(X, n0, count, ji, jf, False, R, P, c, s)
        for lane in range(count):
            g = grad[n0 + lane] if gradients else none
            dist[n0 + lane], hint = lane_clearance(
                lane,
                ji,
                jf,
                obj_ints,
                obj_reals,
                pairs,
                R,
                P,
                world,
                spheres,
                lower,
                witness,
                scratch,
                g,
                hint,
                math.inf,
            )
            index[n0 + lane] = hint
    return dist, index, grad


@njit(cache=True, nogil=True)
def object_rows(X, ji, jf, obj_ints, obj_reals):
    """The objects' rows in the world (N, n_obj, 15) for X (N, D), placed by the compiled FK."""
    N = X.shape[0]
    out = np.zeros((N, obj_ints.shape[0], 15))  # a capsule leaves 8 columns unused
    R, P, c, s = block_buffers(ji.shape[0])
    for n0 in range(0, N, LANES):
        count = min(LANES, N - n0)
        block_placements(X, n0, count, ji, jf, False, R, P, c, s)
        for lane in range(count):
            place_objects(lane, obj_ints, obj_reals, R, P, out[n0 + lane])
    return out


@njit(cache=True, nogil=True)
def pair_distances(X, ji, jf, obj_ints, obj_reals, pairs):
    """Signed distance [m] of every pair (N, n_pairs) for X (N, D), no pair skipped."""
    N = X.shape[0]
    n_obj = obj_ints.shape[0]
    out = np.empty((N, pairs.shape[0]))
    R, P, c, s = block_buffers(ji.shape[0])
    world, scratch = np.empty((n_obj, 15)), np.empty(9)
    kinds = obj_ints[:, 0]
    for n0 in range(0, N, LANES):
        count = min(LANES, N - n0)
        block_placements(X, n0, count, ji, jf, False, R, P, c, s)
        for lane in range(count):
            place_objects(lane, obj_ints, obj_reals, R, P, world)
            for i in range(pairs.shape[0]):
                a, b = pairs[i, 0], pairs[i, 1]
                out[n0 + lane, i] = pair_distance(kinds, world, a, b, scratch, math.inf)
    return out


@njit(cache=True, nogil=True)
def clearance_buffers(nj, n_obj, n_pairs):
    """Scratch for :func:`clearance_at`: single-lane placements, object rows, pair bounds, witnesses.

    The last item (1,) remembers the last closest pair (-1: none yet), evaluated first next time.
    """
    R, P, c, s = block_buffers(nj, 1)
    world, spheres, lower = np.empty((n_obj, 15)), np.empty((n_obj, 5)), np.empty(n_pairs)
    return R, P, c, s, world, spheres, lower, np.empty(9), np.empty(9), np.full(1, -1, dtype=np.int64)


@njit(cache=True, nogil=True)
def clearance_at(x, ji, jf, obj_ints, obj_reals, pairs, buffers, g):
    """Clearance [m] and closest pair of one configuration ``x`` (1, D), with its own FK pass.

    For a caller without placements of its own; ``lm``'s clearance row calls
    :func:`lane_clearance` on the placements its residual has computed already.

    ``buffers`` from :func:`clearance_buffers`; the gradient goes into ``g`` (D,) unless it is
    empty; the witness (points and normal, see :mod:`~coopik.model.collision.distance`) stays in
    ``buffers[7]``. The pair found first is the last call's closest (a solver's steps are small),
    so that most pairs fall to their bounds; of pairs at equal distance, which one is reported
    may depend on it.
    """
    R, P, c, s, world, spheres, lower, witness, scratch, last = buffers
    placements(x, ji, jf, False, R, P, c, s)
    d, i = lane_clearance(
        LANE0, ji, jf, obj_ints, obj_reals, pairs, R, P, world, spheres, lower, witness, scratch, g, last[0], math.inf
    )
    last[0] = i
    return d, i


@njit(cache=True, nogil=True)
def world_clearances(world, kinds, pairs):
    """Clearance (N,) [m], closest pair (N,) and its witness (N, 9) from object rows in the world (N, n_obj, 15).

    For placements from elsewhere (Pinocchio's ``oMg``); see :func:`clearances`.
    """
    N, n_obj = world.shape[0], world.shape[1]
    dist = np.empty(N)
    index = np.empty(N, dtype=np.int64)
    witness = np.zeros((N, 9))
    spheres, lower, scratch = np.empty((n_obj, 5)), np.empty(pairs.shape[0]), np.empty(9)
    hint = -1
    for n in range(N):
        dist[n], hint = closest_pair(kinds, world[n], spheres, pairs, lower, witness[n], scratch, hint, math.inf)
        index[n] = hint
    return dist, index, witness


@njit(cache=True, nogil=True)
def world_pair_distances(world, kinds, pairs):
    """Signed distance [m] of every pair (N, n_pairs) from object rows in the world (N, n_obj, 15)."""
    out = np.empty((world.shape[0], pairs.shape[0]))
    scratch = np.empty(9)
    for n in range(world.shape[0]):
        for i in range(pairs.shape[0]):
            a, b = pairs[i, 0], pairs[i, 1]
            out[n, i] = pair_distance(kinds, world[n], a, b, scratch, math.inf)
    return out
