"""lm's compiled solve with goals: the same answers and measures as the general path, in one call."""

from __future__ import annotations

import numpy as np
import pytest

import coopik
from coopik import paper
from coopik.exceptions import InputError
from coopik.goals import Orientation
from coopik.solvers.lm import LocalSolver

FACING = [Orientation(axis="z", direction=(0.0, -1.0, 0.0)), Orientation(axis="z", direction=(0.0, 1.0, 0.0))]
GOALS = {  # the kinds of goals the compiled call measures
    "axis goals": {"collision": False, "orientation": FACING},
    "collision": {},
    "axis goals and collision": {"orientation": FACING},
}
POINTS = 12


def _walk(problem) -> list:
    """Warm solves along the paper's circle, each from the answer before."""
    path, x, out = coopik.paths.circular(POINTS), paper.x0(1), []
    for target in path:
        out.append(problem.solve(target, paper.RELATIVE, x))
        x = out[-1].x
    return out


def _general_path(monkeypatch) -> None:
    """Send every solve with goals to the general path (solve, then Problem's measures)."""
    checked = LocalSolver.solve_checked

    def without_goals(self, *args, goals=None, **kwargs):
        return None if goals is not None else checked(self, *args, **kwargs)

    monkeypatch.setattr(LocalSolver, "solve_checked", without_goals)


@pytest.mark.parametrize("algorithm", ["hybrid", "lm"])
@pytest.mark.parametrize("kind", GOALS)
def test_the_compiled_goal_solve_gives_the_general_paths_answers_and_measures(
    youbot_pair, monkeypatch, kind, algorithm
):
    problem = coopik.bind(youbot_pair, algorithm=algorithm, **GOALS[kind])
    compiled = _walk(problem)
    _general_path(monkeypatch)
    general = _walk(problem)
    for a, b in zip(compiled, general):
        assert a.found and b.found
        np.testing.assert_array_equal(a.x, b.x)
        np.testing.assert_allclose(a.errors, b.errors, rtol=0, atol=1e-15)
        for name in ("orientation_errors", "clearance"):
            if getattr(b, name) is None:
                assert getattr(a, name) is None
            else:
                np.testing.assert_allclose(getattr(a, name), getattr(b, name), rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("algorithm", ["hybrid", "lm"])
def test_a_missed_point_is_rescued_and_measured_as_the_general_path_does_it(youbot_pair, monkeypatch, algorithm):
    # both tools facing straight up while the bar is held level: the arms cannot; the compiled
    # call's miss goes on to the rescue with its own starts counted, the generator drawn once
    up = [Orientation(axis="z", direction=(0.0, 0.0, 1.0))] * 2
    settings = (
        coopik.HybridSettings(global_rounds=1, global_settings={"max_generations": 5})
        if algorithm == "hybrid"
        else None
    )
    problem = coopik.bind(youbot_pair, algorithm=algorithm, settings=settings, collision=False, orientation=up)
    target = coopik.paths.circular(2)[0]

    def solve() -> tuple:
        rng = np.random.default_rng(7)
        solution = problem.solve(target, paper.RELATIVE, paper.x0(1), rng=rng)
        return solution, rng.integers(2**32)

    compiled, after = solve()
    _general_path(monkeypatch)
    general, after_general = solve()
    assert not compiled.found and not general.found
    np.testing.assert_array_equal(compiled.x, general.x)
    assert compiled.evaluations == general.evaluations and compiled.phase == general.phase
    np.testing.assert_array_equal(compiled.orientation_errors, general.orientation_errors)
    assert np.nanmax(compiled.orientation_errors) >= problem.angle_tolerance
    assert after == after_general  # the same draws from the caller's generator


def test_a_bad_value_with_goals_is_reported_by_the_checks_as_without_them(youbot_pair):
    problem = coopik.bind(youbot_pair, orientation=FACING)
    with pytest.raises(InputError, match="target"):
        problem.solve(np.array([np.nan, 0.0, 0.0]), paper.RELATIVE, paper.x0(1))
    x_prev = paper.x0(1).copy()
    x_prev[0] = youbot_pair.upper[0] + 1.0
    with pytest.raises(InputError, match="x_prev"):
        problem.solve(coopik.paths.circular(2)[0], paper.RELATIVE, x_prev)
