"""Tests of coopik.optimizers.driver: minimize on every kind of objective, and both loops agreeing."""

from __future__ import annotations

import numpy as np
import pytest
from optimizer_support import box, cooperative_problem, sphere

from coopik.exceptions import InputError
from coopik.optimizers import StoppingObjective, make_settings, minimize, names


@pytest.fixture(scope="module")
def cooperative():
    return cooperative_problem()


# ---- a plain callable and a stopping objective run on the Python loop ----------------------


@pytest.mark.parametrize("algorithm", names())
def test_a_plain_python_callable_runs_with_every_algorithm(algorithm):
    calls = []

    def f(X):
        calls.append(X.shape)
        return np.sum((X - 0.25) ** 2, axis=1)

    result = minimize(
        f, box(3, 1.0), algorithm=algorithm, settings=make_settings(algorithm, max_generations=500), rng=4, target=1e-2
    )
    assert result.found and result.fun <= 1e-2 and result.errors is None
    assert result.evaluations == sum(n for n, _ in calls) and all(d == 3 for _, d in calls)
    assert result.fun == float(f(result.x[None])[0])


class _BoxSphere:
    """A Python objective with its own stop test: every |x_j| below 0.1, aux = |x| per coordinate."""

    def __call__(self, X):
        return self.evaluate(X)[0]

    def evaluate(self, X):
        return sphere(X), np.abs(X)

    def finished(self, x_best, f_best, aux_best):
        return bool(np.all(aux_best < 0.1))


@pytest.mark.parametrize("algorithm", names())
def test_a_stopping_objective_stops_by_its_own_test_and_reports_its_aux_values(algorithm):
    objective = _BoxSphere()
    assert isinstance(objective, StoppingObjective)
    result = minimize(
        objective, box(3, 5.0), algorithm=algorithm, settings=make_settings(algorithm, max_generations=2000), rng=1
    )
    assert result.found and result.generations < 2000
    np.testing.assert_array_equal(result.errors, np.abs(result.x))
    assert np.all(result.errors < 0.1) and not np.all(np.abs(result.x) < 1e-3)  # it stopped at 0.1, not later
    with pytest.raises(InputError, match="own stop test"):
        minimize(objective, box(3, 5.0), algorithm=algorithm, target=1.0)


# ---- the compiled driver matches the Python driver ---------------------------------------


@pytest.mark.parametrize("algorithm", names())
def test_compiled_and_python_drivers_agree_on_the_cooperative_problem(algorithm, cooperative):
    robot, problem = cooperative
    settings = make_settings(algorithm, max_generations=300)
    compiled = minimize(problem, robot.bounds, algorithm=algorithm, settings=settings, rng=5)
    python = minimize(
        problem, robot.bounds, algorithm=algorithm, settings=settings, rng=5, callback=lambda x, f, g: None
    )
    np.testing.assert_array_equal(compiled.x, python.x)
    assert compiled.fun == python.fun
    assert compiled.generations == python.generations
    assert compiled.evaluations == python.evaluations
    assert compiled.found == python.found
    np.testing.assert_array_equal(compiled.history, python.history)
    np.testing.assert_allclose(compiled.errors, python.errors, rtol=0, atol=1e-15)


def test_a_registered_kernel_runs_on_the_compiled_driver_without_calling_python(cooperative, monkeypatch):
    robot, problem = cooperative

    def no_python(*args):
        raise AssertionError("the compiled driver called the Python objective")

    for name in ("__call__", "evaluate", "finished"):
        monkeypatch.setattr(type(problem), name, no_python)
    result = minimize(problem, robot.bounds, algorithm="sde", settings=make_settings("sde", max_generations=5), rng=0)
    assert result.generations == 5 and result.errors.shape == (robot.n_ee,)


def test_compiled_and_python_drivers_agree_when_the_stop_test_fires(cooperative):
    robot, problem = cooperative
    compiled = minimize(problem, robot.bounds, algorithm="cfpso", rng=1)
    python = minimize(problem, robot.bounds, algorithm="cfpso", rng=1, callback=lambda x, f, g: None)
    assert compiled.found and python.found
    assert compiled.generations == python.generations < 1000
    np.testing.assert_array_equal(compiled.x, python.x)
    assert np.all(compiled.errors < 1e-4)
