"""The population objective with axis goals and collision avoidance (coopik.problem.goal_objective), and its solvers."""

from __future__ import annotations

import math

import numpy as np
import pytest

import coopik
from coopik.exceptions import InputError, SettingsError
from coopik.goals import Orientation, resolve_goals
from coopik.optimizers import make_settings, minimize
from coopik.paper import PART1_X0, RELATIVE
from coopik.problem.goal_objective import GoalProblem
from coopik.problem.paper_objective import CooperativeIKProblem, ProblemSettings
from coopik.solvers.hybrid import HybridSettings, HybridSolver
from coopik.solvers.lm import goal_kernel, goal_targets, local_kernel

CLOSE = np.array([[0.0, -0.25, 0.0]])  # [m] end-effectors so close that the paper's x0 neighbourhood collides
REACHABLE = (0.99, 0.0, -0.15)  # the master's tool z near the one of its least-motion answer at the circle's start


@pytest.fixture(scope="module")
def target():
    return coopik.paths.circular(200)[0]


@pytest.fixture(scope="module")
def population(youbot_pair):
    rng = np.random.default_rng(7)
    lower, upper = youbot_pair.bounds
    X = lower + rng.random((21, youbot_pair.dof)) * (upper - lower)
    X[0] = PART1_X0
    X[1, 4] = upper[4] + 0.1  # one outside its bounds: the limit penalty counts
    return X


@pytest.fixture(scope="module")
def goals(youbot_pair):
    # a full rotation on the master (two axis goals), an axis on the other, both weighted
    rotation = Orientation(rotation=np.eye(3)[[1, 2, 0]].T, weight=0.5)
    axis = Orientation(axis="-x", direction=(0.0, 1.0, 1.0), weight=2.0)
    return resolve_goals(youbot_pair, [rotation, axis], {"clearance": 0.05})


def _numpy_objective(robot, problem, goals, X):
    """f and the auxiliary columns from robot.placements and CollisionModel.clearances."""
    s = problem.settings
    positions, rotations = robot.placements(X)
    e = np.linalg.norm(problem.targets[None] - positions, axis=2)
    world_axes = np.einsum("ngab,gb->nga", rotations[:, goals.frames], goals.axes)
    chords = np.linalg.norm(goals.directions[0][None] - world_axes, axis=2)
    clearance, _ = goals.collision.clearances(X)
    shortfall = np.maximum(0.0, goals.clearance - clearance)
    lower, upper = robot.bounds
    penalty = (np.minimum(X - lower, 0.0) ** 2 + np.maximum(X - upper, 0.0) ** 2).sum(axis=1)
    motion = np.linalg.norm(X - problem.x_prev, axis=1)
    f = s.alpha * (e.sum(axis=1) + chords @ goals.weights) + s.beta * motion + s.delta * (penalty + shortfall)
    return f, np.column_stack([e, chords, shortfall])


def test_objective_is_the_numpy_formula(youbot_pair, goals, population, target):
    problem = GoalProblem.from_goals(youbot_pair, target, RELATIVE, PART1_X0, None, goals)
    f, aux = problem.evaluate(population)
    f_ref, aux_ref = _numpy_objective(youbot_pair, problem, goals, population)
    assert aux.shape == (population.shape[0], youbot_pair.n_ee + goals.count + 1)
    assert goals.count == 3
    assert np.any(aux_ref[:, -1] > 0) and np.any(aux_ref[:, -1] == 0)  # both sides of the clearance
    np.testing.assert_allclose(aux, aux_ref, rtol=0, atol=1e-12)
    np.testing.assert_allclose(f, f_ref, rtol=1e-13, atol=1e-12)
    np.testing.assert_array_equal(problem.errors(population), aux[:, : youbot_pair.n_ee])
    np.testing.assert_array_equal(problem(population), f)


def test_without_goals_it_is_the_papers_objective_exactly(youbot_pair, population, target):
    for settings in (None, ProblemSettings(objective_norm="squared", beta=0.3)):
        paper = CooperativeIKProblem(youbot_pair, target, RELATIVE, PART1_X0, settings)
        plain = GoalProblem(youbot_pair, paper.targets, PART1_X0, settings)
        f, e = plain.evaluate(population)
        f_ref, e_ref = paper.evaluate(population)
        np.testing.assert_array_equal(f, f_ref)
        np.testing.assert_array_equal(e, e_ref)


def test_stop_test(youbot_pair, goals, target):
    problem = GoalProblem.from_goals(youbot_pair, target, RELATIVE, PART1_X0, None, goals)
    tol = problem.settings.tolerance
    chord = 2.0 * math.sin(0.5 * problem.settings.angle_tolerance)  # the chord of the angle tolerance
    # goals 0 and 1 are a full rotation's x and z axes: each within the angle over sqrt(2)
    tight = 2.0 * math.sin(0.5 * problem.settings.angle_tolerance / math.sqrt(2.0))
    np.testing.assert_allclose(problem.kernel.chord_tolerances, [tight, tight, chord])
    x = PART1_X0.copy()
    met = np.array([0.5 * tol, 0.5 * tol, 0.0, 0.0, 0.0, 0.0])
    assert problem.finished(x, 1.0, met)
    for column, value in ((1, tol), (2, tight), (3, 0.5 * (tight + chord)), (4, 1.001 * chord), (5, 1e-12)):
        aux = met.copy()
        aux[column] = value
        assert not problem.finished(x, 1.0, aux), column
    for column, value in ((3, np.nextafter(tight, 0.0)), (4, np.nextafter(chord, 0.0))):
        aux = met.copy()
        aux[column] = value
        assert problem.finished(x, 1.0, aux), column
    outside = x.copy()
    outside[4] = youbot_pair.upper[4] + 1e-9
    assert not problem.finished(outside, 1.0, met)  # strict bounds
    loose = GoalProblem.from_goals(
        youbot_pair, target, RELATIVE, PART1_X0, ProblemSettings(strict_bounds=False, orientation_tolerance=0.1), goals
    )
    assert loose.finished(outside, 1.0, met)
    aux = met.copy()
    aux[2:5] = 0.06  # below the rotation axes' chord of 0.1 rad / sqrt(2)
    assert loose.finished(x, 1.0, aux)  # the orientation tolerance [rad] is its own


def test_python_and_compiled_drivers_agree(youbot_pair, goals, target):
    problem = GoalProblem.from_goals(youbot_pair, target, CLOSE, PART1_X0, None, goals)
    settings = make_settings("sde", max_generations=40)
    compiled = minimize(problem, youbot_pair.bounds, settings=settings, rng=3)
    python = minimize(problem, youbot_pair.bounds, settings=settings, rng=3, callback=lambda x, f, g: None)
    np.testing.assert_array_equal(compiled.x, python.x)
    np.testing.assert_array_equal(compiled.errors, python.errors)
    assert compiled.fun == python.fun and compiled.generations == python.generations


def test_bad_input(youbot_pair, target):
    targets = np.vstack([target, target + RELATIVE[0], [0.0, 0.0, 1.0]])
    with pytest.raises(InputError):
        GoalProblem(youbot_pair, targets, PART1_X0, None, [2], [[0.0, 0.0, 1.0]])  # no end-effector 2
    with pytest.raises(InputError):
        GoalProblem(youbot_pair, targets, PART1_X0, None, [0], [[0.0, 0.0, 0.0]])  # a zero axis
    with pytest.raises(InputError):
        GoalProblem(youbot_pair, targets[:2], PART1_X0, None, [0], [[0.0, 0.0, 1.0]])  # no direction row
    slow = coopik.CooperativeRobot.youbots(backend="pinocchio")
    with pytest.raises(SettingsError, match="compiled kinematics"):
        GoalProblem(slow, targets, PART1_X0, None, [0], [[0.0, 0.0, 1.0]])


def test_sde_meets_an_axis_goal(youbot_pair, target):
    orientation = [Orientation(axis="z", direction=REACHABLE), None]
    sol = coopik.solve_ik(youbot_pair, target, RELATIVE, PART1_X0, algorithm="sde", rng=0, orientation=orientation)
    assert sol.found and sol.generations < 1000
    assert np.all(sol.errors < 1e-4)
    assert sol.orientation_errors[0] < 1e-4 and np.isnan(sol.orientation_errors[1])


def test_sde_keeps_the_clearance(youbot_pair, target):
    free = coopik.solve_ik(youbot_pair, target, CLOSE, PART1_X0, algorithm="sde", rng=0)
    model = resolve_goals(youbot_pair, None, True).collision
    assert free.found and model.clearances(free.x[None])[0][0] < 0.0  # without it, the arms collide
    sol = coopik.solve_ik(youbot_pair, target, CLOSE, PART1_X0, algorithm="sde", rng=0, collision=True)
    assert sol.found and np.all(sol.errors < 1e-4)
    assert sol.clearance >= 0.02


def test_hybrid_rescue_searches_with_the_goals(youbot_pair, target):
    goals = resolve_goals(youbot_pair, [Orientation(axis="z", direction=REACHABLE), None], True)
    settings = HybridSettings()
    kernel = goal_kernel(local_kernel(youbot_pair, 1e-9, settings), goals)
    targets = goal_targets(np.vstack([target, target + CLOSE[0]]), goals)
    x, found, evaluations, generations = HybridSolver().rescue(youbot_pair, PART1_X0, targets, 3, kernel, settings)
    errors, clearance = goals.measure(youbot_pair, x[None])
    positions = youbot_pair.positions(x[None])[0]
    assert found and generations > 0
    assert np.linalg.norm(positions - targets[:2], axis=1).max() < 1e-9
    assert errors[0, 0] < 1e-6 and clearance[0] >= 0.02
