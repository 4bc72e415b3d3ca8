"""The primitives' signed distances against coal, on random poses."""

from __future__ import annotations

import coal
import numpy as np
import pinocchio as pin
import pytest

from coopik.collision.distance import pair_distance
from coopik.collision.fitting import Primitive

SHAPES = ("capsule", "sphere", "box")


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


def _cases(first: str, second: str, n: int, seed: int):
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


@pytest.mark.parametrize(
    ("first", "second"), [("capsule", "capsule"), ("sphere", "capsule"), ("capsule", "sphere"), ("sphere", "sphere")]
)
def test_capsules_and_spheres_are_exact(first, second):
    cases = list(_cases(first, second, 1500, seed=1))
    reference = np.array([c[0] for c in cases])
    ours = np.array([c[1] for c in cases])
    assert np.any(reference < 0) and np.any(reference > 0)  # both sides of contact are covered
    np.testing.assert_allclose(ours, reference, rtol=0, atol=1e-9)


@pytest.mark.parametrize(
    ("first", "second"), [("box", "capsule"), ("capsule", "box"), ("box", "sphere"), ("sphere", "box"), ("box", "box")]
)
def test_boxes_are_exact_to_coals_tolerance_and_never_larger(first, second):
    cases = list(_cases(first, second, 1500, seed=2))
    reference = np.array([c[0] for c in cases])
    ours = np.array([c[1] for c in cases])
    assert np.any(reference < 0) and np.any(reference > 0)
    # coal's GJK/EPA stop within their tolerances; ours are closed form
    np.testing.assert_allclose(ours, reference, rtol=0, atol=1e-6)
    assert np.all(ours <= reference + 1e-9)


@pytest.mark.parametrize(("first", "second"), [(a, b) for a in SHAPES for b in SHAPES])
def test_witness_points_lie_on_the_shapes_along_the_normal(first, second):
    for _, d, out, a, b in _cases(first, second, 300, seed=3):
        p1, p2, n = out[0:3], out[3:6], out[6:9]
        assert np.linalg.norm(n) == pytest.approx(1.0, abs=1e-12)
        # along the normal, overlapping or not (the gradient relies on it)
        np.testing.assert_allclose(p2 - p1, d * n, rtol=0, atol=1e-9)
        assert a.contains(p1, tol=1e-9)[0] and b.contains(p2, tol=1e-9)[0]
