"""The primitives' signed distances against coal, on random poses."""

from __future__ import annotations

import numpy as np
import pytest
from collision_support import random_pairs

SHAPES = ("capsule", "sphere", "box")


@pytest.mark.parametrize(
    ("first", "second"), [("capsule", "capsule"), ("sphere", "capsule"), ("capsule", "sphere"), ("sphere", "sphere")]
)
def test_capsules_and_spheres_are_exact(first, second):
    cases = list(random_pairs(first, second, 1500, seed=1))
    reference = np.array([c[0] for c in cases])
    ours = np.array([c[1] for c in cases])
    assert np.any(reference < 0) and np.any(reference > 0)  # both sides of contact are covered
    np.testing.assert_allclose(ours, reference, rtol=0, atol=1e-9)


@pytest.mark.parametrize(
    ("first", "second"), [("box", "capsule"), ("capsule", "box"), ("box", "sphere"), ("sphere", "box"), ("box", "box")]
)
def test_boxes_are_exact_to_coals_tolerance_and_never_larger(first, second):
    cases = list(random_pairs(first, second, 1500, seed=2))
    reference = np.array([c[0] for c in cases])
    ours = np.array([c[1] for c in cases])
    assert np.any(reference < 0) and np.any(reference > 0)
    # coal's GJK/EPA stop within their tolerances; ours are closed form
    np.testing.assert_allclose(ours, reference, rtol=0, atol=1e-6)
    assert np.all(ours <= reference + 1e-9)


@pytest.mark.parametrize(("first", "second"), [(a, b) for a in SHAPES for b in SHAPES])
def test_witness_points_lie_on_the_shapes_along_the_normal(first, second):
    for _, d, out, a, b in random_pairs(first, second, 300, seed=3):
        p1, p2, n = out[0:3], out[3:6], out[6:9]
        assert np.linalg.norm(n) == pytest.approx(1.0, abs=1e-12)
        # along the normal, overlapping or not (the gradient relies on it)
        np.testing.assert_allclose(p2 - p1, d * n, rtol=0, atol=1e-9)
        assert a.contains(p1, tol=1e-9)[0] and b.contains(p2, tol=1e-9)[0]
