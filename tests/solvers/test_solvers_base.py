"""Tests of coopik.solvers.base: the registry of every algorithm, the one IKSolution they all
return, and the settings check they share.
"""

from __future__ import annotations

import numpy as np
import pytest

import coopik
from coopik import paper
from coopik.exceptions import SettingsError
from coopik.solvers import PHASES, HybridSettings, IKSolution, get_solver

FIRST_CIRCLE_POINT = coopik.paths.circular(200)[0]


# ---- the registry (the unknown-name error of every registry: tests/test_registry.py) ------------


def test_the_algorithms_are_hybrid_lm_then_every_population_algorithm_in_the_optimizers_order():
    assert coopik.algorithms() == ["hybrid", "lm", *coopik.optimizers.names()]
    assert coopik.solvers.DEFAULT_ALGORITHM == coopik.algorithms()[0]


def test_unknown_algorithm_raises_settings_error_listing_every_valid_name(youbot_pair):
    with pytest.raises(SettingsError) as err:
        coopik.solve_ik(youbot_pair, FIRST_CIRCLE_POINT, paper.RELATIVE, paper.PART1_X0, algorithm="nope")
    assert "nope" in str(err.value)
    for name in coopik.algorithms():
        assert name in str(err.value)
    assert err.value.field == "algorithm" and err.value.choices == tuple(coopik.algorithms())
    with pytest.raises(SettingsError, match="unknown algorithm 'nope'"):
        coopik.track_path(
            youbot_pair,
            coopik.paths.circular(200)[:2],
            paper.RELATIVE,
            paper.PART1_X0,
            algorithm="nope",
            progress=False,
        )


# ---- every algorithm through solve_ik ------------------------------------------------------------


@pytest.mark.parametrize("algorithm", coopik.algorithms())
def test_every_algorithm_reports_errors_motion_and_found_consistent_with_its_x(youbot_pair, algorithm):
    sol = coopik.solve_ik(youbot_pair, FIRST_CIRCLE_POINT, paper.RELATIVE, paper.PART1_X0, algorithm=algorithm, rng=0)
    assert isinstance(sol, IKSolution)
    assert sol.x.shape == (youbot_pair.dof,) and sol.phase in PHASES
    errors = np.linalg.norm(
        youbot_pair.positions(sol.x)[0] - np.vstack([FIRST_CIRCLE_POINT, FIRST_CIRCLE_POINT + paper.RELATIVE]), axis=1
    )
    np.testing.assert_allclose(sol.errors, errors, rtol=0, atol=1e-12)
    step = sol.x - paper.PART1_X0
    assert sol.motion == pytest.approx(np.linalg.norm(step), abs=1e-12)
    assert sol.max_step == pytest.approx(np.abs(step).max(), abs=1e-12)
    assert sol.in_bounds == bool(youbot_pair.in_bounds(sol.x)[0])
    tolerance = get_solver(algorithm).default_tolerance
    assert sol.found == (bool((errors < tolerance).all()) and sol.in_bounds)


# ---- the settings check --------------------------------------------------------------------------


@pytest.mark.parametrize("algorithm", coopik.algorithms())
def test_settings_of_an_unrelated_class_raise_settings_error(youbot_pair, algorithm):
    own = get_solver(algorithm).settings_class
    others = {get_solver(n).settings_class for n in coopik.algorithms()} - {own}
    for cls in sorted((c for c in others if not issubclass(c, own)), key=lambda c: c.__name__):
        with pytest.raises(SettingsError, match=own.__name__):
            coopik.solve_ik(
                youbot_pair, FIRST_CIRCLE_POINT, paper.RELATIVE, paper.PART1_X0, algorithm=algorithm, settings=cls()
            )


def test_lm_rejects_hybrid_settings_whose_global_rescue_it_would_ignore(youbot_pair):
    with pytest.raises(SettingsError, match="LMSettings"):
        coopik.solve_ik(
            youbot_pair,
            FIRST_CIRCLE_POINT,
            paper.RELATIVE,
            paper.PART1_X0,
            algorithm="lm",
            settings=HybridSettings(global_algorithm="de"),
        )
