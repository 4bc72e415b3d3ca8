"""Closest points of two segments, parallel and degenerate ones included."""

from __future__ import annotations

import numpy as np
import pytest

from coopik.model.collision.segments import segment_segment


def _brute_segments(p0, p1, q0, q1, m=201):
    """The least distance over an m x m grid of the two segments' points: at least the true one,
    and at most (|p1 - p0| + |q1 - q0|) / (2 (m - 1)) above it (0.0036 of the test's norm for m = 201)."""
    s = np.linspace(0, 1, m)
    P = p0 + s[:, None] * (p1 - p0)
    Q = q0 + s[:, None] * (q1 - q0)
    return np.min(np.linalg.norm(P[:, None] - Q[None], axis=2))


def test_segment_segment_handles_parallel_and_degenerate_segments():
    rng = np.random.default_rng(4)
    for _ in range(200):
        p0, d = rng.normal(size=3), rng.normal(size=3)
        q0 = p0 + rng.normal(size=3) * 0.3
        kind = rng.integers(4)
        p1 = p0 + d
        q1 = q0 + (d * rng.uniform(-2, 2) if kind == 0 else (np.zeros(3) if kind == 1 else rng.normal(size=3)))
        if kind == 3:
            p1 = p0.copy()
        d2, s, t = segment_segment(tuple(p0), tuple(p1), tuple(q0), tuple(q1))
        assert 0 <= s <= 1 and 0 <= t <= 1
        gap = np.linalg.norm(p0 + s * (p1 - p0) - q0 - t * (q1 - q0))
        assert gap == pytest.approx(np.sqrt(d2), abs=1e-12)
        brute = _brute_segments(p0, p1, q0, q1)
        assert np.sqrt(d2) <= brute + 1e-12
        assert np.sqrt(d2) >= brute - 0.01 * np.linalg.norm(np.r_[p1 - p0, q1 - q0])
