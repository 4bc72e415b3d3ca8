"""Helpers of the collision tests: random shapes in random poses, with coal's distance beside ours."""

from __future__ import annotations

import coal
import numpy as np
import pinocchio as pin

from coopik.model.collision.distance import pair_distance
from coopik.model.collision.fitting import Primitive


def _rotation(rng: np.random.Generator) -> np.ndarray:
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    return pin.Quaternion(q[3], q[0], q[1], q[2]).matrix()


def _shape(kind: str, rng: np.random.Generator) -> tuple[coal.CollisionGeometry, Primitive]:
    if kind == "capsule":
        r, half = rng.uniform(0.02, 0.2), rng.uniform(0.0, 0.4)
        return coal.Capsule(r, 2 * half), Primitive.capsule([0, 0, -half], [0, 0, half], r)
    if kind == "sphere":
        r = rng.uniform(0.02, 0.2)
        return coal.Sphere(r), Primitive.capsule(np.zeros(3), np.zeros(3), r)
    half = rng.uniform(0.02, 0.4, 3)
    return coal.Box(*(2 * half)), Primitive.box(np.zeros(3), np.eye(3), half)


def random_pairs(first: str, second: str, n: int, seed: int):
    """Random poses of two random shapes: coal's distance, ours, and our witness."""
    rng = np.random.default_rng(seed)
    request = coal.DistanceRequest()
    for _ in range(n):
        ga, pa = _shape(first, rng)
        gb, pb = _shape(second, rng)
        Ra, Rb = _rotation(rng), _rotation(rng)
        ta, tb = rng.uniform(-0.5, 0.5, 3), rng.uniform(-0.5, 0.5, 3)
        reference = coal.distance(
            ga, coal.Transform3s(Ra, ta), gb, coal.Transform3s(Rb, tb), request, coal.DistanceResult()
        )
        a, b = pa.moved(Ra, ta), pb.moved(Rb, tb)
        world = np.array([a.row(), b.row()])
        out = np.empty(9)
        ours = pair_distance(np.array([a.kind, b.kind]), world, 0, 1, out)
        yield reference, ours, out, a, b
