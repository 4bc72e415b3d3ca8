"""Tests of coopik.paths.sampling: the checks and resampling every path type shares."""

from __future__ import annotations

import numpy as np
import pytest

from coopik import paths
from coopik.exceptions import InputError
from coopik.paths import sampling


@pytest.mark.parametrize("value", [2, 17, np.int64(5), paths.MAX_POINTS])
def test_count_accepts_integers_from_2_to_the_cap(value):
    assert sampling.count(value, "points") == int(value)


@pytest.mark.parametrize("value", [1, 0, -3, 2.0, True, "4", None, paths.MAX_POINTS + 1])
def test_count_refuses_anything_else_naming_the_argument(value):
    with pytest.raises(InputError, match="points") as info:
        sampling.count(value, "points")
    assert info.value.name == "points"


@pytest.mark.parametrize("call", [lambda: sampling.finite(float("nan"), "z"), lambda: sampling.pair((0.6,), "z")])
def test_non_finite_numbers_and_short_pairs_are_refused(call):
    with pytest.raises(InputError, match="z"):
        call()


def test_as_points_names_the_argument_and_the_first_bad_point():
    with pytest.raises(InputError, match=r"path has NaN or infinite values at point index 1") as info:
        sampling.as_points([[0, 0, 0], [0, np.inf, 0]], "path")
    assert info.value.name == "path"


def test_resampling_keeps_the_ends_exactly():
    vertices = np.array([[0.1, 0.2, 0.3], [0.7, -0.2, 0.3], [0.9, 0.4, 0.35]])
    for out in (sampling.linear_resample(vertices, 7), sampling.arclength_resample(vertices, 7)):
        assert out.shape == (7, 3)
        np.testing.assert_array_equal(out[[0, -1]], vertices[[0, -1]])


def test_polyline_length_sums_the_segments():
    assert paths.polyline_length([[0, 0, 0], [3, 0, 0], [3, 4, 0]]) == 7.0
