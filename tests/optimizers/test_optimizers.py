"""Tests of coopik.optimizers: the five algorithms behind one interface (reconstruction §4, §6).

Every registered algorithm on the benchmark functions, with the same seed giving the same
numbers and honest bookkeeping. The tests of the package's modules: test_optimizers_base.py
(settings), test_optimizers_objective.py, test_optimizers_driver.py, test_optimizers_operators.py
(the paper's constants and each algorithm's operators) and test_registry.py.

The benchmark budgets and tolerances below were chosen from 20 seeds per case: every case
reached its tolerance on all 20 (the tests use three of them). Where an algorithm cannot
reach 1e-3 in a budget that keeps this file fast, the looser tolerance is stated with the
reason beside the case.
"""

from __future__ import annotations

import numpy as np
import pytest
from optimizer_support import box, sphere

from coopik import paper
from coopik.optimizers import KABCSettings, get, make_settings, minimize, names

SEEDS = (0, 1, 2)


def rosenbrock(X: np.ndarray) -> np.ndarray:
    return np.sum(100.0 * (X[:, 1:] - X[:, :-1] ** 2) ** 2 + (1.0 - X[:, :-1]) ** 2, axis=1)


def rastrigin(X: np.ndarray) -> np.ndarray:
    return 10.0 * X.shape[1] + np.sum(X**2 - 10.0 * np.cos(2.0 * np.pi * X), axis=1)


# (function, D, half-width of the box, global minimiser)
BENCHMARKS = {
    "sphere": (sphere, 8, 5.0, np.zeros(8)),
    "rosenbrock": (rosenbrock, 8, 2.048, np.ones(8)),
    "rastrigin": (rastrigin, 4, 5.12, np.zeros(4)),
}

# (benchmark, algorithm) -> (settings, tolerance on f - f_min). Runs stop once f <= tolerance.
CASES = {
    ("sphere", "sde"): (dict(max_generations=400), 1e-6),
    ("sphere", "de"): (dict(max_generations=400), 1e-6),
    ("sphere", "cfpso"): (dict(max_generations=400), 1e-6),
    # The paper's FPA takes 80 % tiny Levy steps (0.01 scale): ~650 generations to 1e-3.
    ("sphere", "fpa"): (dict(max_generations=1000), 1e-3),
    ("sphere", "kabc"): (dict(max_generations=400), 1e-6),
    ("rosenbrock", "sde"): (dict(max_generations=1000), 1e-6),
    # DE/rand/1 with F = 0.5 stagnates on Rosenbrock at N = 30; F = 0.7, CR = 0.9 does not.
    ("rosenbrock", "de"): (dict(max_generations=1000, F=0.7, CR=0.9), 1e-6),
    # Global-best PSO creeps along the curved valley: about 1e-2 after 1500 generations, so
    # 0.1 (far below the local minimum f ~ 3.99 near x1 = -1, where a swarm may also stall).
    ("rosenbrock", "cfpso"): (dict(max_generations=1500, population=60), 0.1),
    # The paper's FPA likewise: ~0.1 after 2000 generations; Yang's branch reaches 1e-6 (below).
    ("rosenbrock", "fpa"): (dict(max_generations=2500), 0.5),
    # Basic ABC's one-dimension moves are slow along the valley: 0.5 in <= 850 generations.
    ("rosenbrock", "kabc"): (dict(max_generations=2000, population=40), 0.5),
    ("rastrigin", "sde"): (dict(max_generations=500, population=40), 1e-6),
    ("rastrigin", "de"): (dict(max_generations=500), 1e-6),
    # With 30 particles PSO ends in a local minimum (f ~ 1 or 2) in ~40 % of runs; 100 do not.
    ("rastrigin", "cfpso"): (dict(max_generations=500, population=100), 1e-3),
    # The paper's FPA does not leave Rastrigin's local minima in 3000 generations; Yang's
    # branch (global pollination with probability 1 - p) does, in ~900.
    ("rastrigin", "fpa"): (dict(max_generations=2000, global_if="rand>p"), 1e-3),
    ("rastrigin", "kabc"): (dict(max_generations=500), 1e-6),
}


def run(name: str, algorithm: str, settings: dict, seed, tolerance: float | None = None):
    f, d, half, _ = BENCHMARKS[name]
    return minimize(
        f, box(d, half), algorithm=algorithm, settings=make_settings(algorithm, **settings), rng=seed, target=tolerance
    )


# ---- registry (its unknown-name error: tests/test_registry.py) --------------------------


def test_names_lists_the_paper_method_and_classic_de_then_the_papers_baselines():
    assert names()[:2] == ["sde", "de"]
    assert sorted(names()[2:]) == sorted(set(paper.ALGORITHMS) - {"sde"})


# ---- benchmarks --------------------------------------------------------------------------


def test_the_benchmark_cases_are_every_registered_algorithm_on_every_benchmark():
    assert set(CASES) == {(b, a) for b in BENCHMARKS for a in names()}


@pytest.mark.parametrize("benchmark", list(BENCHMARKS))
@pytest.mark.parametrize("algorithm", names())
def test_algorithm_reaches_the_stated_tolerance_on_benchmark(algorithm, benchmark):
    settings, tolerance = CASES[(benchmark, algorithm)]
    minimiser = BENCHMARKS[benchmark][3]
    for seed in SEEDS:
        result = run(benchmark, algorithm, settings, seed, tolerance)
        assert result.fun <= tolerance, f"{algorithm} on {benchmark}, seed {seed}: f = {result.fun:.3g}"
        assert result.found
        assert result.generations < settings["max_generations"]
        if tolerance <= 1e-3:
            # Small f means near the minimiser here (no other point has f this small).
            assert np.max(np.abs(result.x - minimiser)) < 0.05


def test_fpa_with_yangs_branch_reaches_1e_6_on_rosenbrock():
    # The counterpart of the loose paper-FPA Rosenbrock case above: the operators are right,
    # the paper's branch probabilities are just slow.
    for seed in SEEDS:
        result = run("rosenbrock", "fpa", dict(max_generations=2000, global_if="rand>p"), seed, 1e-6)
        assert result.fun <= 1e-6


# ---- determinism -------------------------------------------------------------------------

SHORT = dict(max_generations=60)


@pytest.mark.parametrize("algorithm", names())
def test_same_seed_gives_identical_results(algorithm):
    a = run("rastrigin", algorithm, SHORT, 7)
    b = run("rastrigin", algorithm, SHORT, 7)
    np.testing.assert_array_equal(a.x, b.x)
    assert a.fun == b.fun
    assert a.generations == b.generations
    np.testing.assert_array_equal(a.history, b.history)


@pytest.mark.parametrize("algorithm", names())
def test_different_seeds_give_different_results(algorithm):
    a = run("rastrigin", algorithm, SHORT, 7)
    b = run("rastrigin", algorithm, SHORT, 8)
    assert not np.array_equal(a.x, b.x)
    assert a.fun != b.fun


@pytest.mark.parametrize("algorithm", names())
def test_seed_int_and_generator_seeded_the_same_agree(algorithm):
    a = run("rastrigin", algorithm, SHORT, 11)
    b = run("rastrigin", algorithm, SHORT, np.random.default_rng(11))
    np.testing.assert_array_equal(a.x, b.x)
    assert a.fun == b.fun
    assert a.generations == b.generations


# ---- result bookkeeping ------------------------------------------------------------------


@pytest.mark.parametrize("algorithm", names())
def test_history_is_non_increasing_and_evaluations_are_counted(algorithm):
    settings = make_settings(algorithm, max_generations=80)
    calls = []

    def counted(X):
        calls.append(X.shape[0])
        return rastrigin(X)

    result = minimize(counted, box(4, 5.12), algorithm=algorithm, settings=settings, rng=3)
    assert result.generations == 80  # no target: the whole budget is used
    assert result.history.shape == (result.generations + 1,)
    assert np.all(np.diff(result.history) <= 0.0)
    assert result.history[-1] == result.fun
    assert result.fun == float(rastrigin(result.x[None])[0])
    initial = get(algorithm).initial_size(settings)
    assert calls[0] == initial
    assert all(n == settings.population for n in calls[1:])
    assert result.evaluations == sum(calls) == initial + result.generations * settings.population


@pytest.mark.parametrize("algorithm", names())
def test_generations_never_exceed_max_generations(algorithm):
    for gmax in (1, 5):
        result = run("rosenbrock", algorithm, dict(max_generations=gmax), 0, tolerance=0.0)
        assert result.generations == gmax
        assert not result.found


def test_kabc_initial_population_is_the_food_sources():
    assert get("kabc").initial_size(KABCSettings()) == 20
    result = run("sphere", "kabc", dict(max_generations=3), 0)
    assert result.evaluations == 20 + 3 * 30
