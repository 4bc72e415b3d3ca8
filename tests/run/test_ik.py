"""Tests of coopik.solve_ik: SDE on the youBot pair (the paper's Algorithm 1), seeds with every algorithm."""

from __future__ import annotations

import re

import numpy as np
import pytest

import coopik
from coopik import paper
from coopik.exceptions import InputError
from coopik.optimizers import SDESettings

N_TARGETS = 10


def reachable_targets(robot, n, seed):
    """FK-sampled targets: x uniform in the bounds, target = p1(x), relative = p2(x) - p1(x).

    Kept are samples whose grippers lie in the well-conditioned part of the workspace,
    0.1 m < z < 0.6 m and |x|, |y| < 1.6 m. Near the top of the reach (z -> 0.753 m, the
    vertical singularity) a height change costs joint motion of the order of sqrt(dz), so the
    minimiser of f' there keeps an error; near the edge of the ±2 m platform box the penalty
    competes with the error. Both are properties of the paper's objective, not of the solver.
    """
    X = robot.sample(40 * n, np.random.default_rng(seed))
    P = robot.positions(X)
    keep = np.all((P[:, :, 2] > 0.1) & (P[:, :, 2] < 0.6) & (np.abs(P[:, :, :2]) < 1.6).all(axis=2), axis=1)
    X, P = X[keep][:n], P[keep][:n]
    assert X.shape[0] == n
    return X, P


def test_sde_solves_fk_sampled_targets_from_the_middle_to_1e4_strictly_inside_the_bounds(youbot_pair):
    lower, upper = youbot_pair.bounds
    _, P = reachable_targets(youbot_pair, N_TARGETS, seed=2021)
    # starting from the middle the platforms travel up to ~2 m: more generations than the paper's 1000
    settings = SDESettings(max_generations=3000)
    for i in range(N_TARGETS):
        target, relative = P[i, 0], P[i, 1:] - P[i, 0]
        sol = coopik.solve_ik(youbot_pair, target, relative, youbot_pair.middle, "sde", settings, rng=i)
        p = youbot_pair.positions(sol.x)[0]
        errors = np.linalg.norm(p - np.vstack([target, target + relative]), axis=1)
        assert sol.found, (i, sol.errors)
        assert np.all(errors < 1e-4), (i, errors)
        np.testing.assert_allclose(sol.errors, errors, atol=1e-12)
        assert np.all((sol.x > lower) & (sol.x < upper)), i
        assert sol.in_bounds
        assert sol.motion == pytest.approx(np.linalg.norm(sol.x - youbot_pair.middle), rel=1e-12)
        assert sol.max_step == pytest.approx(np.abs(sol.x - youbot_pair.middle).max(), rel=1e-12)
        assert 0 < sol.generations <= 3000
        assert sol.evaluations == 30 * (sol.generations + 1)
        assert sol.time > 0


def test_sde_solves_the_first_circle_point_from_part1_x0_with_paper_settings(youbot_pair):
    target = coopik.paths.circular(200)[0]
    sol = coopik.solve_ik(youbot_pair, target, paper.RELATIVE, paper.PART1_X0, "sde", rng=1)
    assert sol.found and np.all(sol.errors < 1e-4)
    assert sol.generations < 1000
    assert sol.fun == pytest.approx(1.5 * sol.errors.sum() + 0.6 * sol.motion, rel=1e-9)


@pytest.mark.parametrize("algorithm", coopik.algorithms())
def test_same_seed_gives_identical_x_whether_given_as_an_int_or_a_generator(youbot_pair, algorithm):
    target = np.array([0.6, 0.1, 0.35])
    a, b = (coopik.solve_ik(youbot_pair, target, paper.RELATIVE, paper.PART1_X0, algorithm, rng=7) for _ in range(2))
    np.testing.assert_array_equal(a.x, b.x)
    assert a.generations == b.generations and a.fun == b.fun
    d = coopik.solve_ik(youbot_pair, target, paper.RELATIVE, paper.PART1_X0, algorithm, rng=np.random.default_rng(7))
    np.testing.assert_array_equal(a.x, d.x)


@pytest.mark.parametrize("algorithm", coopik.optimizers.names())
def test_another_seed_gives_a_population_algorithm_another_x(youbot_pair, algorithm):
    target = np.array([0.6, 0.1, 0.35])
    a, c = (coopik.solve_ik(youbot_pair, target, paper.RELATIVE, paper.PART1_X0, algorithm, rng=s) for s in (7, 8))
    assert not np.array_equal(a.x, c.x)


def test_nan_target_raises_input_error(youbot_pair):
    with pytest.raises(InputError, match="target"):
        coopik.solve_ik(youbot_pair, [np.nan, 0.0, 0.35], paper.RELATIVE, paper.PART1_X0)


@pytest.mark.parametrize(
    "target, culprit",
    [
        ([True, 0.0, 0.35], "a bool (True)"),
        (np.array([True, False, True]), "a bool"),
        ([0.6, 0.0, 0.35 + 0.1j], "a complex number ((0.35+0.1j))"),
        (np.array([0.6, 0.0, 0.35], dtype=np.complex128), "a complex number"),
    ],
    ids=["bool-in-list", "bool-array", "complex-in-list", "complex-array-with-zero-imaginary-part"],
)
def test_a_bool_or_complex_target_is_refused_not_converted(youbot_pair, target, culprit):
    with pytest.raises(
        InputError, match=re.escape(f"target must be 3 numbers [m] (real: no bool, no complex), got {culprit}")
    ):
        coopik.solve_ik(youbot_pair, target, paper.RELATIVE, paper.PART1_X0, "lm")


def test_a_bool_or_complex_relative_is_refused_not_converted(youbot_pair):
    for relative in ([[0.0, True, 0.0]], [[0.0, -0.5 + 0j, 0.0]]):
        with pytest.raises(InputError, match=r"relative must be .*real: no bool, no complex"):
            coopik.solve_ik(youbot_pair, [0.6, 0.0, 0.35], relative, paper.PART1_X0, "lm")


def test_target_20m_away_raises_input_error_mentioning_reach(youbot_pair):
    with pytest.raises(InputError, match="reach") as err:
        coopik.solve_ik(youbot_pair, [20.0, 0.0, 0.35], paper.RELATIVE, paper.PART1_X0)
    assert "mm1_tool" in str(err.value)


def test_slave_target_out_of_reach_names_the_slave_frame(youbot_pair):
    with pytest.raises(InputError, match="mm2_tool"):
        coopik.solve_ik(youbot_pair, [0.6, 0.0, 0.35], [[0.0, -20.0, 0.0]], paper.PART1_X0)


def test_reach_bounds_every_sampled_end_effector_distance(youbot_pair):
    reach = youbot_pair.reach()
    P = youbot_pair.positions(youbot_pair.sample(2000, 3))
    assert np.all(np.linalg.norm(P, axis=2) <= reach)
    assert np.all(reach < 5.0)  # and it is not vacuous: a ±2 m box plus a 0.75 m arm


def test_x_prev_outside_the_bounds_raises_input_error(youbot_pair):
    x_prev = paper.x0(1)
    x_prev[0] = 3.0
    with pytest.raises(InputError, match="mm1_base_x"):
        coopik.solve_ik(youbot_pair, [0.6, 0.0, 0.35], paper.RELATIVE, x_prev)


def test_generation_budget_of_one_reports_not_found_honestly(youbot_pair):
    sol = coopik.solve_ik(
        youbot_pair,
        [0.9, 0.3, 0.2],
        paper.RELATIVE,
        paper.PART1_X0,
        "sde",
        settings=SDESettings(max_generations=1),
        rng=0,
    )
    assert sol.generations <= 1
    assert not sol.found
    assert np.any(sol.errors >= 1e-4)
