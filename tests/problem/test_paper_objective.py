"""Tests of coopik.problem.paper_objective: the cooperative objective f'(X) of eqs. 11-18 and the stop test.

f' is held against a direct numpy evaluation of reconstruction.md §3, with the end-effector
positions from Pinocchio (not from the compiled kernel the problem uses). A robot on the
Pinocchio backend runs the same formula on the Python driver; it is held against the compiled one.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import coopik
from coopik import paper
from coopik.exceptions import CoopikError, InputError, SettingsError
from coopik.model.kinematics import PinocchioFK
from coopik.optimizers import make_settings, minimize
from coopik.problem.paper_objective import (
    PAPER_TOLERANCE,
    CooperativeIKProblem,
    CooperativeKernel,
    ProblemSettings,
    evaluate_population,
    evaluate_positions,
    stop_test,
)

TARGET = np.array([0.6, 0.1, 0.35])


def numpy_fprime(robot, X, target, relative, x_prev, alpha=1.5, beta=0.6, delta=1000.0, squared=False):
    """Eqs. 12-18 written out: returns f'(X) (N,) and e (N, n_ee)."""
    X = np.atleast_2d(X)
    P = PinocchioFK(robot.model, robot.frame_ids, robot.to_q).positions(X)  # (N, n_ee, 3)
    targets = np.vstack([target, np.asarray(target) + np.asarray(relative)])  # p_k* = p_1* + relative
    e = np.linalg.norm(targets[None] - P, axis=2)  # eqs. 12-13
    x_error = np.linalg.norm(X - x_prev, axis=1)  # eq. 14
    lower, upper = robot.bounds
    P_l = np.sum(np.where(X <= lower, (X - lower) ** 2, 0.0), axis=1)  # eq. 16
    P_u = np.sum(np.where(X >= upper, (X - upper) ** 2, 0.0), axis=1)  # eq. 17
    if squared:
        f = alpha * np.sum(e**2, axis=1) + beta * x_error**2
    else:
        f = alpha * np.sum(e, axis=1) + beta * x_error  # eq. 15
    return f + delta * (P_l + P_u), e  # eq. 18


def population(robot, n=200, seed=0):
    """Rows inside the bounds, rows outside (below and above), and rows exactly on a bound."""
    rng = np.random.default_rng(seed)
    lower, upper = robot.bounds
    span = upper - lower
    inside = robot.sample(n, rng)
    outside = lower - 0.2 * span + rng.random((n, robot.dof)) * 1.4 * span
    on_bound = inside[:4].copy()
    on_bound[0] = lower
    on_bound[1] = upper
    on_bound[2, 4] = lower[4]
    on_bound[3, 12] = upper[12]
    X = np.vstack([inside, outside, on_bound])
    assert (~robot.in_bounds(outside)).sum() > n // 2  # most of them really are outside
    return X


def test_paper_defaults_are_alpha_15_beta_06_delta_1000_rule_max_and_the_solvers_tolerance():
    s = ProblemSettings()
    assert (s.alpha, s.beta, s.delta, s.tolerance) == (1.5, 0.6, 1000.0, None)
    assert s.stop_rule == "max" and s.objective_norm == "norm"
    assert PAPER_TOLERANCE == 1e-4


def test_resolved_fills_in_only_a_missing_tolerance():
    assert ProblemSettings().resolved(1e-9) == ProblemSettings(tolerance=1e-9)
    explicit = ProblemSettings(alpha=2.0, tolerance=1e-3)
    assert explicit.resolved(1e-9) == explicit
    assert ProblemSettings(stop_rule="sum").resolved(PAPER_TOLERANCE).stop_rule == "sum"
    with pytest.raises(SettingsError, match="tolerance"):
        ProblemSettings().resolved(0.0)


def test_the_problem_resolves_a_missing_tolerance_to_the_papers(youbot_pair):
    problem = CooperativeIKProblem(youbot_pair, TARGET, paper.RELATIVE, paper.PART1_X0)
    assert problem.settings == ProblemSettings(tolerance=PAPER_TOLERANCE)
    assert problem.kernel.tolerance == PAPER_TOLERANCE
    tight = CooperativeIKProblem(youbot_pair, TARGET, paper.RELATIVE, paper.PART1_X0, ProblemSettings(tolerance=1e-9))
    assert tight.kernel.tolerance == 1e-9


def test_the_kernel_names_its_data_and_shares_the_robots_tree(youbot_pair):
    settings = ProblemSettings(alpha=2.0, beta=0.25, delta=10.0, tolerance=1e-5, stop_rule="sum", strict_bounds=False)
    problem = CooperativeIKProblem(youbot_pair, TARGET, paper.RELATIVE, paper.PART1_X0, settings)
    k = problem.kernel
    assert isinstance(k, CooperativeKernel)
    assert k.tree is youbot_pair.tree_arrays  # packed once per robot, not per problem
    np.testing.assert_array_equal(k.targets, problem.targets)
    np.testing.assert_array_equal(k.x_prev, paper.PART1_X0)
    np.testing.assert_array_equal(k.lower, youbot_pair.bounds[0])
    np.testing.assert_array_equal(k.upper, youbot_pair.bounds[1])
    assert (k.alpha, k.beta, k.delta, k.squared, k.tolerance, k.rule, k.strict) == (
        2.0,
        0.25,
        10.0,
        False,
        1e-5,
        1,
        False,
    )


def test_fprime_matches_numpy_eqs_12_to_18_on_populations_with_out_of_bounds_rows(youbot_pair):
    X = population(youbot_pair)
    x_prev = paper.PART1_X0
    problem = CooperativeIKProblem(youbot_pair, TARGET, paper.RELATIVE, x_prev)
    f, e = problem.evaluate(X)
    f_ref, e_ref = numpy_fprime(youbot_pair, X, TARGET, paper.RELATIVE, x_prev)
    np.testing.assert_allclose(e, e_ref, rtol=0, atol=1e-12)
    np.testing.assert_allclose(f, f_ref, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(problem(X), f_ref, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(problem.errors(X), e_ref, rtol=0, atol=1e-12)


def test_penalty_is_zero_inside_and_on_the_bounds_and_quadratic_outside(youbot_pair):
    lower, upper = youbot_pair.bounds
    problem = CooperativeIKProblem(youbot_pair, TARGET, paper.RELATIVE, paper.PART1_X0)
    base, _ = numpy_fprime(youbot_pair, paper.PART1_X0, TARGET, paper.RELATIVE, paper.PART1_X0, delta=0.0)
    for j, value, excess in [
        (4, lower[4], 0.0),
        (4, lower[4] - 0.01, 0.01),
        (6, upper[6] + 0.03, 0.03),
        (0, upper[0] + 0.5, 0.5),
    ]:
        x = paper.x0(1)
        x[j] = value
        f_no_penalty, _ = numpy_fprime(youbot_pair, x, TARGET, paper.RELATIVE, paper.PART1_X0, delta=0.0)
        np.testing.assert_allclose(problem(x)[0] - f_no_penalty[0], 1000.0 * excess**2, rtol=1e-9, atol=1e-12)
    assert problem(paper.PART1_X0)[0] == pytest.approx(base[0], abs=1e-12)


def test_weights_of_the_settings_enter_the_objective(youbot_pair):
    X = population(youbot_pair, n=50, seed=1)
    settings = ProblemSettings(alpha=2.0, beta=0.25, delta=10.0)
    problem = CooperativeIKProblem(youbot_pair, TARGET, paper.RELATIVE, paper.PART1_X0, settings)
    f_ref, _ = numpy_fprime(youbot_pair, X, TARGET, paper.RELATIVE, paper.PART1_X0, alpha=2.0, beta=0.25, delta=10.0)
    np.testing.assert_allclose(problem(X), f_ref, rtol=1e-12, atol=1e-12)


def test_targets_of_the_other_end_effectors_are_p1_plus_relative(youbot_pair):
    relative = np.array([[0.1, -0.45, 0.05]])
    problem = CooperativeIKProblem(youbot_pair, TARGET, relative, paper.PART1_X0)
    np.testing.assert_allclose(problem.targets, [TARGET, TARGET + relative[0]], atol=0)
    # e2 = 0 exactly where mm2 sits at p1* + relative
    p = youbot_pair.positions(paper.PART1_X0)[0]
    problem = CooperativeIKProblem(youbot_pair, p[0], p[1] - p[0], paper.PART1_X0)
    np.testing.assert_allclose(problem.errors(paper.PART1_X0)[0], [0.0, 0.0], atol=1e-12)
    assert problem(paper.PART1_X0)[0] == pytest.approx(0.0, abs=1e-11)


def test_relative_given_as_a_flat_3_vector_is_accepted_for_two_end_effectors(youbot_pair):
    problem = CooperativeIKProblem(youbot_pair, TARGET, [0.0, -0.5, 0.0], paper.PART1_X0)
    np.testing.assert_allclose(problem.targets[1], TARGET + [0.0, -0.5, 0.0])


def test_squared_variant_is_the_sum_of_squares_and_differs_from_the_paper_norms(youbot_pair):
    X = population(youbot_pair, n=50, seed=2)
    norm = CooperativeIKProblem(youbot_pair, TARGET, paper.RELATIVE, paper.PART1_X0)
    squared = CooperativeIKProblem(
        youbot_pair, TARGET, paper.RELATIVE, paper.PART1_X0, ProblemSettings(objective_norm="squared")
    )
    f_sq_ref, _ = numpy_fprime(youbot_pair, X, TARGET, paper.RELATIVE, paper.PART1_X0, squared=True)
    np.testing.assert_allclose(squared(X), f_sq_ref, rtol=1e-12, atol=1e-12)
    assert np.all(np.abs(squared(X) - norm(X)) > 1e-6)
    # the errors themselves are still Euclidean norms
    np.testing.assert_allclose(squared.errors(X), norm.errors(X), atol=0)


def test_evaluate_rejects_a_population_of_the_wrong_width(youbot_pair):
    problem = CooperativeIKProblem(youbot_pair, TARGET, paper.RELATIVE, paper.PART1_X0)
    with pytest.raises(InputError, match="16"):
        problem(np.zeros((4, 8)))


def test_motion_is_the_distance_from_x_prev(youbot_pair):
    X = population(youbot_pair, n=10, seed=3)
    problem = CooperativeIKProblem(youbot_pair, TARGET, paper.RELATIVE, paper.PART1_X0)
    np.testing.assert_allclose(problem.motion(X), np.linalg.norm(X - paper.PART1_X0, axis=1))


# ---- settings ------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "field, value",
    [
        ("tolerance", -1e-4),
        ("tolerance", 0.0),
        ("alpha", -1.0),
        ("beta", math.nan),
        ("delta", math.inf),
        ("stop_rule", "median"),
        ("objective_norm", "l1"),
        ("strict_bounds", "yes"),
    ],
)
def test_invalid_problem_setting_raises_settings_error_naming_the_field(field, value):
    with pytest.raises(SettingsError, match=field):
        ProblemSettings(**{field: value})


def test_unknown_stop_rule_message_lists_the_valid_rules():
    with pytest.raises(SettingsError) as err:
        ProblemSettings(stop_rule="median")
    for rule in ("max", "sum", "fprime"):
        assert rule in str(err.value)


def test_a_tolerance_of_none_means_the_solvers_default_and_survives_a_dict_round_trip():
    s = ProblemSettings(tolerance=None, alpha=2.0)
    assert s.to_dict()["tolerance"] is None
    assert ProblemSettings.from_dict(s.to_dict()) == s


def test_from_dict_rejects_unknown_keys_naming_them_and_accepts_known_ones():
    with pytest.raises(SettingsError, match="nope"):
        ProblemSettings.from_dict({"nope": 1})
    s = ProblemSettings.from_dict({"alpha": 2.0, "stop_rule": "sum"})
    assert s.alpha == 2.0 and s.stop_rule == "sum" and s.beta == 0.6
    assert ProblemSettings.from_dict(None) == ProblemSettings()
    assert ProblemSettings.from_dict(s.to_dict()) == s


def test_settings_errors_are_coopik_errors():
    assert issubclass(SettingsError, CoopikError)


# ---- stop test -----------------------------------------------------------------------------------

LOWER = np.array([-1.0, -1.0])
UPPER = np.array([1.0, 1.0])
INSIDE = np.array([0.0, 0.5])
TOL = 1e-4
MAX, SUM, FPRIME = 0, 1, 2


@pytest.mark.parametrize(
    "e, rule, expected",
    [
        ([5e-5, 9e-5], MAX, True),  # every error below the tolerance
        ([5e-5, 1.1e-4], MAX, False),  # one above
        ([5e-5, 1e-4], MAX, False),  # strict inequality: e < s_stop
        ([5e-5, 9e-5], SUM, False),  # the sum is 1.4e-4
        ([4e-5, 5e-5], SUM, True),
    ],
)
def test_stop_test_position_rules(e, rule, expected):
    assert stop_test(INSIDE, 10.0, np.array(e), LOWER, UPPER, TOL, rule, True) is expected


def test_stop_test_fprime_rule_looks_at_the_objective_only():
    big_e = np.array([1.0, 1.0])
    assert stop_test(INSIDE, 5e-5, big_e, LOWER, UPPER, TOL, FPRIME, True)
    assert not stop_test(INSIDE, 2e-4, np.zeros(2), LOWER, UPPER, TOL, FPRIME, True)


def test_stop_test_strict_bounds_refuses_points_outside_but_accepts_points_on_the_bounds():
    e = np.array([1e-5, 1e-5])
    outside = np.array([0.0, 1.0 + 1e-9])
    assert not stop_test(outside, 0.0, e, LOWER, UPPER, TOL, MAX, True)
    assert stop_test(outside, 0.0, e, LOWER, UPPER, TOL, MAX, False)
    assert stop_test(np.array([-1.0, 1.0]), 0.0, e, LOWER, UPPER, TOL, MAX, True)


def _solution_problem(robot, x_sol, x_prev, **settings):
    p = robot.positions(x_sol)[0]
    return CooperativeIKProblem(robot, p[0], p[1:] - p[0], x_prev, ProblemSettings(**settings))


def test_is_solution_applies_the_rule_of_the_settings(youbot_pair):
    x_sol = youbot_pair.sample(1, 11)[0]
    # x_sol is an exact IK solution, far from x_prev: f' = beta * ||x_sol - x_prev|| >> tolerance
    assert _solution_problem(youbot_pair, x_sol, paper.PART1_X0).is_solution(x_sol)
    assert _solution_problem(youbot_pair, x_sol, paper.PART1_X0, stop_rule="sum").is_solution(x_sol)
    assert not _solution_problem(youbot_pair, x_sol, paper.PART1_X0, stop_rule="fprime").is_solution(x_sol)
    assert _solution_problem(youbot_pair, x_sol, x_sol, stop_rule="fprime").is_solution(x_sol)
    # 2 mm off: not a solution
    off = x_sol.copy()
    off[0] += 2e-3
    assert not _solution_problem(youbot_pair, x_sol, paper.PART1_X0).is_solution(off)


def test_is_solution_with_strict_bounds_refuses_an_exact_solution_outside_the_bounds(youbot_pair):
    x_out = paper.x0(1)
    x_out[4] = -0.05  # mm1_arm_joint_2 below its lower bound 0
    assert not _solution_problem(youbot_pair, x_out, paper.PART1_X0).is_solution(x_out)
    assert _solution_problem(youbot_pair, x_out, paper.PART1_X0, strict_bounds=False).is_solution(x_out)


# ---- input checks --------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "target, relative, x_prev, fragment",
    [
        ([np.nan, 0.0, 0.35], paper.RELATIVE, paper.PART1_X0, "target"),
        ([0.5, np.inf, 0.35], paper.RELATIVE, paper.PART1_X0, "target"),
        ([0.5, 0.35], paper.RELATIVE, paper.PART1_X0, "target"),
        ([[0.5, 0.0, 0.35]], paper.RELATIVE, paper.PART1_X0, "target"),
        (TARGET, [[0.0, -0.5, 0.0], [0.0, 0.5, 0.0]], paper.PART1_X0, "relative"),
        (TARGET, [[0.0, np.nan, 0.0]], paper.PART1_X0, "relative"),
        (TARGET, paper.RELATIVE, paper.PART1_X0[:15], "x_prev"),
        (TARGET, paper.RELATIVE, np.full(16, np.nan), "x_prev"),
    ],
)
def test_bad_inputs_raise_input_error_naming_the_argument(youbot_pair, target, relative, x_prev, fragment):
    with pytest.raises(InputError, match=fragment):
        CooperativeIKProblem(youbot_pair, target, relative, x_prev)


def test_x_prev_outside_the_bounds_raises_input_error_naming_the_joint(youbot_pair):
    x_prev = paper.x0(1)
    x_prev[12] = -0.3  # mm2_arm_joint_2, lower bound 0
    with pytest.raises(InputError) as err:
        CooperativeIKProblem(youbot_pair, TARGET, paper.RELATIVE, x_prev)
    assert "mm2_arm_joint_2" in str(err.value)
    assert "mm1_arm_joint_2" not in str(err.value)


def test_input_error_is_a_coopik_error_and_a_value_error():
    assert issubclass(InputError, CoopikError) and issubclass(InputError, ValueError)
    assert coopik.exceptions.InputError is InputError


# ---- settings of the wrong type, non-numeric targets ----------------------------------------------


def test_settings_given_as_a_dict_raise_settings_error_pointing_to_from_dict(youbot_pair):
    values = ProblemSettings().to_dict()
    with pytest.raises(SettingsError, match="ProblemSettings") as err:
        CooperativeIKProblem(youbot_pair, TARGET, paper.RELATIVE, paper.PART1_X0, settings=values)
    assert "from_dict" in str(err.value)
    # the same values through from_dict are fine
    CooperativeIKProblem(
        youbot_pair, TARGET, paper.RELATIVE, paper.PART1_X0, settings=ProblemSettings.from_dict(values)
    )


@pytest.mark.parametrize("target", ["abc", ["a", "b", "c"], [0.5, "x", 0.35], {"x": 0.5}, [None, 0.0, 0.35], object()])
def test_non_numeric_target_raises_input_error_naming_target(youbot_pair, target):
    with pytest.raises(InputError, match="target"):
        CooperativeIKProblem(youbot_pair, target, paper.RELATIVE, paper.PART1_X0)


# ---- one formula, two kinematics backends ---------------------------------------------------------


def test_the_positions_path_and_the_compiled_kernel_share_the_formula(youbot_pair):
    X = population(youbot_pair, n=60, seed=5)
    for settings in (ProblemSettings(), ProblemSettings(objective_norm="squared", alpha=2.0, delta=3.0)):
        kernel = CooperativeIKProblem(youbot_pair, TARGET, paper.RELATIVE, paper.PART1_X0, settings).kernel
        f, e = np.empty(len(X)), np.empty((len(X), 2))
        f_pos, e_pos = np.empty(len(X)), np.empty((len(X), 2))
        evaluate_population(X, kernel, f, e)
        evaluate_positions(X, youbot_pair.positions(X), kernel, f_pos, e_pos)
        np.testing.assert_array_equal(f_pos, f)  # the compiled FK equals the positions it was given
        np.testing.assert_array_equal(e_pos, e)


@pytest.fixture(scope="module")
def pinocchio_pair() -> coopik.CooperativeRobot:
    return coopik.CooperativeRobot.youbots(backend="pinocchio")


def test_a_pinocchio_backend_problem_has_no_kernel_and_matches_numpy(pinocchio_pair):
    assert pinocchio_pair.tree is None
    problem = CooperativeIKProblem(pinocchio_pair, TARGET, paper.RELATIVE, paper.PART1_X0)
    assert problem.kernel is None  # so minimize runs it on the Python driver
    X = population(pinocchio_pair, n=40, seed=6)
    f, e = problem.evaluate(X)
    f_ref, e_ref = numpy_fprime(pinocchio_pair, X, TARGET, paper.RELATIVE, paper.PART1_X0)
    np.testing.assert_allclose(e, e_ref, rtol=0, atol=1e-12)
    np.testing.assert_allclose(f, f_ref, rtol=1e-12, atol=1e-12)
    x_out = paper.x0(1)
    x_out[4] = -0.05
    assert not _solution_problem(pinocchio_pair, x_out, paper.PART1_X0).is_solution(x_out)
    assert _solution_problem(pinocchio_pair, x_out, paper.PART1_X0, strict_bounds=False).is_solution(x_out)


@pytest.mark.parametrize("seed", [0, 3])
def test_sde_gives_the_same_solution_on_the_pinocchio_backend_as_on_the_compiled_one(youbot_pair, pinocchio_pair, seed):
    target = [0.55, 0.0, 0.40]
    compiled = coopik.solve_ik(youbot_pair, target, paper.RELATIVE, paper.PART1_X0, algorithm="sde", rng=seed)
    slow = coopik.solve_ik(pinocchio_pair, target, paper.RELATIVE, paper.PART1_X0, algorithm="sde", rng=seed)
    assert slow.found and compiled.found
    # The compiled FK reproduces Pinocchio's positions (to the bit on this model), so the runs
    # follow the same trajectory.
    np.testing.assert_allclose(slow.x, compiled.x, rtol=0, atol=1e-9)
    assert slow.generations == compiled.generations
    np.testing.assert_allclose(slow.errors, compiled.errors, rtol=0, atol=1e-12)
    # and the errors are the true ones at x, by Pinocchio's FK
    p = PinocchioFK(pinocchio_pair.model, pinocchio_pair.frame_ids, pinocchio_pair.to_q).positions(slow.x[None])[0]
    targets = np.vstack([target, np.asarray(target) + paper.RELATIVE[0]])
    np.testing.assert_allclose(slow.errors, np.linalg.norm(targets - p, axis=1), rtol=0, atol=1e-15)
    assert np.all(slow.errors < PAPER_TOLERANCE)


def test_the_python_driver_uses_the_same_stop_test_on_both_backends(youbot_pair, pinocchio_pair):
    settings = make_settings("cfpso", max_generations=1000)
    runs = []
    for robot, callback in ((youbot_pair, None), (youbot_pair, lambda x, f, g: None), (pinocchio_pair, None)):
        problem = CooperativeIKProblem(robot, [0.55, 0.0, 0.40], paper.RELATIVE, paper.PART1_X0)
        runs.append(minimize(problem, robot.bounds, algorithm="cfpso", settings=settings, rng=1, callback=callback))
    compiled, python, slow = runs
    assert compiled.found and compiled.generations < 1000
    for other in (python, slow):
        np.testing.assert_array_equal(other.x, compiled.x)
        assert (other.generations, other.found, other.evaluations) == (compiled.generations, True, compiled.evaluations)
        np.testing.assert_array_equal(other.errors, compiled.errors)
