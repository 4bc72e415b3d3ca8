"""Tests of coopik.paths.polyline: paths through waypoints, kept or resampled, and their spec."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from coopik import paths
from coopik.exceptions import InputError

SQUARE = [[0.4, -0.2, 0.35], [0.8, -0.2, 0.35], [0.8, 0.2, 0.35], [0.4, 0.2, 0.35]]


def test_waypoints_without_samples_returns_the_waypoints_themselves():
    p = paths.waypoints(SQUARE)
    np.testing.assert_array_equal(p, SQUARE)
    assert p.shape == (4, 3)


def test_waypoints_linear_resamples_each_segment_uniformly_in_parameter():
    # Two segments of lengths 1 and 3: linear puts the same number of samples on each.
    pts = [[0, 0, 0], [1, 0, 0], [1, 3, 0]]
    p = paths.waypoints(pts, 5, mode="linear")
    np.testing.assert_allclose(p, [[0, 0, 0], [0.5, 0, 0], [1, 0, 0], [1, 1.5, 0], [1, 3, 0]], atol=1e-15)


def test_waypoints_arclength_resamples_at_equal_spacing_along_the_polyline():
    pts = [[0, 0, 0], [1, 0, 0], [1, 3, 0]]
    p = paths.waypoints(pts, 9, mode="arclength")
    np.testing.assert_allclose(p[:3], [[0, 0, 0], [0.5, 0, 0], [1, 0, 0]], atol=1e-15)
    np.testing.assert_allclose(p[-1], [1, 3, 0], atol=1e-15)
    # Total length 4 m in 8 steps: 0.5 m each (no corner is straddled here).
    np.testing.assert_allclose(np.linalg.norm(np.diff(p, axis=0), axis=1), 0.5, atol=1e-14)


def test_waypoints_arclength_ignores_repeated_waypoints():
    p = paths.waypoints([[0, 0, 0], [0, 0, 0], [2, 0, 0]], 5, mode="arclength")
    np.testing.assert_allclose(p[:, 0], [0, 0.5, 1, 1.5, 2], atol=1e-15)


def test_waypoints_validation_errors():
    with pytest.raises(InputError, match="at least 2"):
        paths.waypoints([[0, 0, 0]])
    with pytest.raises(InputError, match=r"shape \(M, 3\)"):
        paths.waypoints([[0, 0], [1, 1]])
    with pytest.raises(InputError, match="NaN or infinite.*index 1"):
        paths.waypoints([[0, 0, 0], [np.nan, 0, 0]])
    with pytest.raises(InputError, match="mode"):
        paths.waypoints(SQUARE, 10, mode="spline")
    with pytest.raises(InputError, match="samples"):
        paths.waypoints(SQUARE, 1)
    with pytest.raises(InputError, match="zero length"):
        paths.waypoints([[1, 1, 1], [1, 1, 1]], 5, mode="arclength")


def test_waypoints_spec_gives_the_waypoints_or_the_resampled_polyline():
    kept = paths.WaypointsPath(type="waypoints", waypoints=SQUARE)
    np.testing.assert_array_equal(kept.generate(Path(".")), SQUARE)
    assert kept.point_count() == 4
    resampled = paths.WaypointsPath(type="waypoints", waypoints=SQUARE, points=9, mode="arclength")
    np.testing.assert_array_equal(resampled.generate(Path(".")), paths.waypoints(SQUARE, 9, mode="arclength"))
    assert resampled.point_count() == 9
