"""Tests of coopik.paths.curves: the paper's four paths (reconstruction §5.5) and their specs."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from coopik import paths
from coopik.exceptions import InputError

M = 200
PERIMETER = 0.6 + 2.0 * math.sqrt(0.17)  # [m] of the paper's trapezoid


def s_at(k: int, m: int = M) -> float:
    """The paper's s_k = (k - 1) / (M - 1), k 1-based."""
    return (k - 1) / (m - 1)


# ---- shapes and ends ---------------------------------------------------------------------


@pytest.mark.parametrize("name", paths.names())
def test_paper_paths_default_to_200_points_of_3_finite_floats_at_z_035(name):
    p = paths.get(name)()
    assert p.shape == (M, 3)
    assert p.dtype == np.float64
    assert np.all(np.isfinite(p))
    assert np.all(p[:, 2] == 0.35)


@pytest.mark.parametrize("name", paths.names())
def test_points_argument_sets_the_number_of_points(name):
    assert paths.get(name)(17).shape == (17, 3)
    assert paths.get(name)(2).shape == (2, 3)


def test_sinusoidal_starts_at_03_0_and_ends_at_09_0():
    p = paths.sinusoidal()
    np.testing.assert_allclose(p[0], [0.3, 0.0, 0.35], atol=1e-15)
    np.testing.assert_allclose(p[-1], [0.9, 0.0, 0.35], atol=1e-15)


@pytest.mark.parametrize("name", [n for n in paths.names() if n != "sinusoidal"])
def test_closed_paper_paths_end_where_they_start(name):
    p = paths.get(name)()
    np.testing.assert_allclose(p[-1], p[0], atol=1e-15)


def test_circular_and_rose_start_at_08_0():
    np.testing.assert_allclose(paths.circular()[0], [0.8, 0.0, 0.35], atol=1e-15)
    np.testing.assert_allclose(paths.rose()[0], [0.8, 0.0, 0.35], atol=1e-15)


# ---- the exact formulas ------------------------------------------------------------------


@pytest.mark.parametrize("k", [1, 2, 37, 100, 150, 200])
def test_sinusoidal_matches_the_reconstruction_formula(k):
    s = s_at(k)
    expected = [0.3 + 0.6 * s, 0.15 * math.sin(4 * math.pi * s), 0.35]
    np.testing.assert_allclose(paths.sinusoidal()[k - 1], expected, rtol=0, atol=1e-15)


@pytest.mark.parametrize("k", [1, 2, 37, 100, 150, 200])
def test_circular_matches_the_reconstruction_formula(k):
    s = s_at(k)
    expected = [0.6 + 0.2 * math.cos(2 * math.pi * s), 0.2 * math.sin(2 * math.pi * s), 0.35]
    np.testing.assert_allclose(paths.circular()[k - 1], expected, rtol=0, atol=1e-15)


@pytest.mark.parametrize("k", [1, 2, 37, 100, 150, 200])
def test_rose_matches_the_reconstruction_formula(k):
    phi = 2 * math.pi * s_at(k)
    r = 0.2 * math.cos(2 * phi)
    expected = [0.6 + r * math.cos(phi), r * math.sin(phi), 0.35]
    np.testing.assert_allclose(paths.rose()[k - 1], expected, rtol=0, atol=1e-15)


def test_circular_has_radius_02_about_06_0():
    p = paths.circular()
    np.testing.assert_allclose(np.hypot(p[:, 0] - 0.6, p[:, 1]), 0.2, atol=1e-15)


def test_circular_and_rose_accept_center_radius_and_z():
    p = paths.circular(50, center=(1.0, -1.0), radius=0.5, z=0.1)
    np.testing.assert_allclose(np.hypot(p[:, 0] - 1.0, p[:, 1] + 1.0), 0.5, atol=1e-14)
    assert np.all(p[:, 2] == 0.1)
    np.testing.assert_allclose(paths.rose(50, center=(1.0, -1.0))[0], [1.2, -1.0, 0.35], atol=1e-15)


def test_rose_passes_through_the_centre_four_times():
    # r = 0 at phi = pi/4, 3pi/4, 5pi/4, 7pi/4, i.e. s = 1/8, 3/8, 5/8, 7/8; M = 9 samples them exactly.
    p = paths.rose(9)
    centre = np.array([0.6, 0.0, 0.35])
    np.testing.assert_allclose(p[[1, 3, 5, 7]], np.tile(centre, (4, 1)), atol=1e-15)
    # With the paper's M = 200 the samples straddle the centre: r changes sign four times.
    phi = 2 * np.pi * np.linspace(0, 1, M)
    r = 0.2 * np.cos(2 * phi)
    assert np.count_nonzero(np.diff(np.sign(r)) != 0) == 4
    # Each crossing has a sample within half a step (0.4 m/rad * 2 pi / 199 / 2 = 6.3 mm) of the centre.
    d = np.linalg.norm(paths.rose() - centre, axis=1)
    s = np.linspace(0, 1, M)
    for crossing in (1 / 8, 3 / 8, 5 / 8, 7 / 8):
        near = np.abs(s - crossing) < 1 / 16
        assert d[near].min() < 0.0064, crossing


@pytest.mark.parametrize(
    "name, length", [("sinusoidal", 1.38), ("circular", 1.26), ("trapezoidal", 1.42), ("rose", 1.94)]
)
def test_paper_path_lengths_match_section_5_5(name, length):
    assert paths.polyline_length(paths.get(name)()) == pytest.approx(length, abs=0.005)


def test_paper_path_points_are_6_to_13_mm_apart():
    for name in paths.names():
        steps = np.linalg.norm(np.diff(paths.get(name)(), axis=0), axis=1)
        assert 0.006 < steps.mean() < 0.013, name
        assert steps.max() < 0.0131, name


# ---- the trapezoid -----------------------------------------------------------------------


def test_trapezoid_perimeter_is_1_42462():
    corners = np.array(paths.TRAPEZOID_CORNERS)
    assert np.linalg.norm(np.diff(corners, axis=0), axis=1).sum() == pytest.approx(1.42462, abs=5e-6)
    assert PERIMETER == pytest.approx(1.42462, abs=5e-6)
    # The sampled polyline only cuts the three corners it does not hit, each by less than a spacing.
    length = paths.polyline_length(paths.trapezoidal())
    assert PERIMETER - 3 * PERIMETER / (M - 1) < length < PERIMETER


def test_trapezoid_is_sampled_at_equal_arc_length_Lk_equals_sk_P():
    p = paths.trapezoidal()
    # The first edge runs from (0.4, -0.2) along +x for 0.4 m: there x = 0.4 + L_k exactly.
    for k in (1, 2, 10, 50):
        L = s_at(k) * PERIMETER
        assert L < 0.4
        np.testing.assert_allclose(p[k - 1], [0.4 + L, -0.2, 0.35], atol=1e-14)
    steps = np.linalg.norm(np.diff(p, axis=0), axis=1)
    spacing = PERIMETER / (M - 1)
    # Chords along an edge equal the arc spacing; only the 3 chords across corners are shorter.
    on_edge = np.isclose(steps, spacing, rtol=0, atol=1e-12)
    assert np.count_nonzero(~on_edge) == 3
    assert np.all(steps[~on_edge] < spacing)


def test_trapezoid_samples_lie_on_the_polygon_and_hit_every_corner():
    p = paths.trapezoidal()[:, :2]
    corners = np.array(paths.TRAPEZOID_CORNERS)
    a, b = corners[:-1], corners[1:]

    def distance_to_polygon(q):
        t = np.clip(np.einsum("ij,ij->i", q - a, b - a) / np.einsum("ij,ij->i", b - a, b - a), 0, 1)
        return np.min(np.linalg.norm(a + t[:, None] * (b - a) - q, axis=1))

    assert max(distance_to_polygon(q) for q in p) < 1e-14
    # The first corner is the first and last sample; the others lie within half a spacing of one.
    np.testing.assert_allclose(p[0], corners[0], atol=1e-15)
    np.testing.assert_allclose(p[-1], corners[0], atol=1e-15)
    spacing = PERIMETER / (M - 1)
    for corner in corners[1:-1]:
        assert np.min(np.linalg.norm(p - corner, axis=1)) <= spacing / 2
    # With a trapezoid whose edges are multiples of the spacing the corners are samples exactly.
    square = paths.trapezoidal(9, corners=[(0, 0), (1, 0), (1, 1), (0, 1), (0, 0)])
    np.testing.assert_allclose(square[::2, :2], [(0, 0), (1, 0), (1, 1), (0, 1), (0, 0)], atol=1e-15)


# ---- validation -------------------------------------------------------------------------


@pytest.mark.parametrize("bad", [1, 0, -5, 2.0, True, "200", None])
@pytest.mark.parametrize("name", paths.names())
def test_points_below_2_or_not_an_integer_is_an_input_error(name, bad):
    with pytest.raises(InputError, match="points"):
        paths.get(name)(bad)


def test_numpy_integer_points_are_accepted():
    assert paths.circular(np.int64(5)).shape == (5, 3)


@pytest.mark.parametrize(
    "call",
    [
        lambda: paths.sinusoidal(z=float("nan")),
        lambda: paths.circular(radius=0.0),
        lambda: paths.circular(radius=float("inf")),
        lambda: paths.circular(center=(0.6,)),
        lambda: paths.rose(center=(0.6, float("nan"))),
        lambda: paths.trapezoidal(corners=[(0, 0)]),
    ],
)
def test_non_finite_or_malformed_parameters_are_input_errors(call):
    with pytest.raises(InputError):
        call()


def test_a_bad_argument_is_an_input_error_naming_it():
    with pytest.raises(InputError) as info:
        paths.circular(radius=-1.0)
    assert info.value.name == "radius"
    with pytest.raises(InputError) as info:
        paths.sinusoidal(1)
    assert info.value.name == "points"


# ---- task.path specs ---------------------------------------------------------------------


@pytest.mark.parametrize("name", paths.names())
def test_a_curve_spec_with_its_defaults_gives_the_curve_with_its_defaults(name):
    spec = paths.path_type(name).spec(type=name)
    np.testing.assert_array_equal(spec.generate(Path(".")), paths.get(name)())
    assert spec.point_count() == M


def test_a_curve_spec_passes_its_options_to_the_curve():
    spec = paths.CircularPath(type="circular", points=20, z=0.3, center=[0.5, 0.1], radius=0.1)
    np.testing.assert_array_equal(spec.generate(Path(".")), paths.circular(20, center=(0.5, 0.1), radius=0.1, z=0.3))
    assert spec.point_count() == 20
