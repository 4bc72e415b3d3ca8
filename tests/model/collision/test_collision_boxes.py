"""Box kernels: a segment's distance to a box, and the bounds that box pairs give up with."""

from __future__ import annotations

import numpy as np
import pytest
from collision_support import random_pairs

from coopik.model.collision.boxes import segment_box
from coopik.model.collision.distance import BOX, CAPSULE, pair_distance


def test_segment_box_is_the_least_distance_along_the_segment():
    rng = np.random.default_rng(5)
    h = (0.3, 0.2, 0.1)
    t = np.linspace(0, 1, 20001)
    for _ in range(200):
        x0, x1 = rng.uniform(-1, 1, 3), rng.uniform(-1, 1, 3)
        d2, s, q = segment_box(tuple(x0), tuple(x1), h)
        points = x0 + t[:, None] * (x1 - x0)
        brute = np.sum((points - np.clip(points, -np.array(h), h)) ** 2, axis=1)
        assert d2 <= brute.min() + 1e-15
        assert d2 == pytest.approx(brute.min(), abs=1e-7)
        assert np.all(np.abs(q) <= np.array(h) + 1e-15)


@pytest.mark.parametrize("second", ["capsule", "box"])
def test_a_cutoff_gives_a_bound_no_smaller_than_itself(second):
    for reference, _, _, a, b in random_pairs("box", second, 300, seed=6):
        world = np.array([a.row(), b.row()])
        kinds = np.array([BOX, CAPSULE if second == "capsule" else BOX])
        for cutoff in (0.0, 0.05, 0.2):
            d = pair_distance(kinds, world, 0, 1, np.empty(9), cutoff)
            # below the cutoff: the exact distance; at or above it: a lower bound at least as large
            assert (d < cutoff and abs(d - reference) < 1e-6) or (cutoff <= d <= reference + 1e-9)
