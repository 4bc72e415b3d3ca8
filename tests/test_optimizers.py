"""Tests of coopik.optimizers: the five algorithms behind one interface (reconstruction §4, §6).

The benchmark budgets and tolerances below were chosen from 20 seeds per case: every case
reached its tolerance on all 20 (the tests use three of them). Where an algorithm cannot
reach 1e-3 in a budget that keeps this file fast, the looser tolerance is stated with the
reason beside the case.
"""

from __future__ import annotations

import math
import subprocess
import sys
import textwrap
from itertools import permutations
from typing import NamedTuple

import numpy as np
import pytest

import coopik
from coopik import paper
from coopik.exceptions import InputError, SettingsError
from coopik.optimizers import (
    CFPSOSettings,
    FPASettings,
    KABCSettings,
    StoppingObjective,
    cfpso,
    compiled_objective,
    fpa,
    get,
    kabc,
    make_settings,
    minimize,
    names,
    register_objective,
    sde,
)
from coopik.optimizers.base import greedy_init
from coopik.problem import CooperativeIKProblem, CooperativeKernel

SEEDS = (0, 1, 2)
# the registered algorithms built on SDE's operators (sde, de), from the registry
DE_FAMILY = [n for n in names() if issubclass(get(n).settings_class, sde.SDESettings)]


def sphere(X: np.ndarray) -> np.ndarray:
    return np.sum(X**2, axis=1)


def rosenbrock(X: np.ndarray) -> np.ndarray:
    return np.sum(100.0 * (X[:, 1:] - X[:, :-1] ** 2) ** 2 + (1.0 - X[:, :-1]) ** 2, axis=1)


def rastrigin(X: np.ndarray) -> np.ndarray:
    return 10.0 * X.shape[1] + np.sum(X**2 - 10.0 * np.cos(2.0 * np.pi * X), axis=1)


def box(d: int, half: float) -> tuple[np.ndarray, np.ndarray]:
    return -half * np.ones(d), half * np.ones(d)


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


@pytest.fixture(scope="module")
def cooperative():
    robot = coopik.CooperativeRobot.youbots()
    x0 = np.array(
        [0, 0, 0, 0, np.pi / 2, -np.pi / 2, np.pi / 2, 0, 0, -0.5, 0, 0, np.pi / 2, -np.pi / 2, np.pi / 2, 0.0]
    )
    return robot, CooperativeIKProblem(robot, [0.55, 0.0, 0.40], [[0.0, -0.5, 0.0]], x0)


# ---- registry ----------------------------------------------------------------------------


# (the unknown-name error of every registry is tested in tests/test_registry.py)


def test_names_lists_the_paper_method_and_classic_de_then_the_papers_baselines():
    assert names()[:2] == ["sde", "de"]
    assert sorted(names()[2:]) == sorted(set(paper.ALGORITHMS) - {"sde"})


def test_every_algorithm_has_its_own_settings_class_and_a_summary():
    classes = {get(a).settings_class for a in names()}
    assert len(classes) == len(names())
    assert all(get(a).summary for a in names())


# ---- the optimizer package knows no problem; objectives plug themselves in ---------------


def test_the_optimizer_package_does_not_import_the_cooperative_problem():
    # `import coopik.optimizers` would run coopik/__init__.py, which imports everything; so the
    # subprocess loads the subpackage under a bare parent package, as a user of it alone would.
    code = textwrap.dedent("""
        import importlib.util, sys, types
        spec = importlib.util.find_spec("coopik")
        parent = types.ModuleType("coopik")
        parent.__path__ = list(spec.submodule_search_locations)
        sys.modules["coopik"] = parent
        import coopik._numba_cache
        coopik._numba_cache.configure()
        import coopik.optimizers
        loaded = sorted(m for m in sys.modules if m.startswith("coopik"))
        assert "coopik.optimizers.sde" in loaded, loaded
        assert not [m for m in ("coopik.problem", "coopik.robot", "coopik.kinematics") if m in loaded], loaded
    """)
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr


def test_the_cooperative_problem_registers_its_kernel_and_a_plain_callable_has_none(cooperative):
    robot, problem = cooperative
    entry = compiled_objective(problem)
    assert entry is not None and entry.kernel_type is CooperativeKernel
    assert isinstance(problem.kernel, CooperativeKernel)
    assert compiled_objective(sphere) is None
    assert compiled_objective(lambda X: X[:, 0]) is None


class _Shift(NamedTuple):
    c: np.ndarray


def test_register_objective_wants_a_new_namedtuple_class():
    with pytest.raises(ValueError, match="NamedTuple"):
        register_objective(tuple, sphere, sphere, sphere)
    with pytest.raises(ValueError, match="NamedTuple"):
        register_objective(dict, sphere, sphere, sphere)
    with pytest.raises(ValueError, match="registered already"):
        register_objective(CooperativeKernel, sphere, sphere, sphere)
    # an unregistered NamedTuple as ``kernel`` is just an attribute: the Python driver runs
    objective = type("WithKernel", (), {"kernel": _Shift(np.zeros(2)), "__call__": lambda self, X: sphere(X)})()
    assert compiled_objective(objective) is None
    assert minimize(objective, box(2, 1.0), settings=make_settings("sde", max_generations=3), rng=0).generations == 3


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


# ---- settings validation -----------------------------------------------------------------


@pytest.mark.parametrize("algorithm", names())
@pytest.mark.parametrize("population", [0, -3])
def test_zero_or_negative_population_raises_naming_population(algorithm, population):
    with pytest.raises(SettingsError, match="'population'"):
        make_settings(algorithm, population=population)


@pytest.mark.parametrize("algorithm", names())
def test_population_below_the_algorithm_minimum_raises_naming_population(algorithm):
    cls = get(algorithm).settings_class
    extra = {"food_sources": 2} if algorithm == "kabc" else {}
    make_settings(algorithm, population=cls.min_population, **extra)  # the minimum itself is fine
    with pytest.raises(SettingsError, match="'population'"):
        make_settings(algorithm, population=cls.min_population - 1, **extra)


@pytest.mark.parametrize("algorithm", names())
@pytest.mark.parametrize("value", [0, 2.5, "30"])
def test_bad_max_generations_raises_naming_it(algorithm, value):
    with pytest.raises(SettingsError, match="'max_generations'"):
        make_settings(algorithm, max_generations=value)


@pytest.mark.parametrize("algorithm", DE_FAMILY)
@pytest.mark.parametrize(("name", "value"), [("F", -0.1), ("F", 2.01), ("F", math.nan), ("CR", -0.01), ("CR", 1.5)])
def test_de_weight_or_crossover_out_of_range_raises_naming_it(algorithm, name, value):
    with pytest.raises(SettingsError, match=f"'{name}'"):
        make_settings(algorithm, **{name: value})


@pytest.mark.parametrize(
    ("algorithm", "name", "value"),
    [("sde", "mutation", "rand2"), ("sde", "switch", "late"), ("de", "mutation", ""), ("fpa", "global_if", "rand=p")],
)
def test_unknown_choice_string_raises_naming_the_field_and_choices(algorithm, name, value):
    with pytest.raises(SettingsError, match=f"'{name}'") as info:
        make_settings(algorithm, **{name: value})
    assert "one of" in str(info.value)


@pytest.mark.parametrize("algorithm", names())
def test_unknown_setting_name_raises_listing_the_valid_ones(algorithm):
    with pytest.raises(SettingsError, match="bogus") as info:
        make_settings(algorithm, bogus=1)
    assert "population" in str(info.value)


@pytest.mark.parametrize(
    ("name", "value"),
    [("C1", 0.0), ("C2", -1.0), ("C1", math.inf), ("vmax_fraction", 0.0), ("vmax_fraction", -0.5)],
)
def test_cfpso_non_positive_values_raise_naming_them(name, value):
    with pytest.raises(SettingsError, match=f"'{name}'"):
        CFPSOSettings(**{name: value})


def test_cfpso_phi_at_most_4_raises_because_the_constriction_is_undefined():
    with pytest.raises(SettingsError, match="'C1' \\+ 'C2' must exceed 4"):
        CFPSOSettings(C1=2.0, C2=2.0)
    CFPSOSettings(C1=2.0, C2=2.0001)  # just above 4 is fine


@pytest.mark.parametrize(
    ("name", "value"),
    [("p", -0.1), ("p", 1.1), ("lam", 0.0), ("lam", 2.0), ("lam", 2.5), ("levy_scale", 0.0), ("levy_scale", math.nan)],
)
def test_fpa_values_out_of_range_raise_naming_them(name, value):
    with pytest.raises(SettingsError, match=f"'{name}'"):
        FPASettings(**{name: value})


@pytest.mark.parametrize(
    ("values", "name"),
    [
        (dict(food_sources=1), "food_sources"),
        (dict(food_sources=20.0), "food_sources"),
        (dict(population=10), "food_sources"),
        (dict(limit=0), "limit"),
        (dict(limit=2.5), "limit"),
    ],
)
def test_kabc_bad_food_sources_or_limit_raise_naming_them(values, name):
    with pytest.raises(SettingsError, match=f"'{name}'"):
        KABCSettings(**values)


def test_settings_of_the_wrong_algorithm_are_rejected():
    with pytest.raises(SettingsError, match="CFPSOSettings"):
        minimize(sphere, box(2, 1.0), algorithm="cfpso", settings=FPASettings())


# ---- the paper's constants and the operators ---------------------------------------------


def test_cfpso_constriction_is_computed_from_phi_4_1():
    s = CFPSOSettings()
    assert s.C1 == s.C2 == 2.05
    assert s.chi == pytest.approx(0.729844, abs=1e-6)
    assert cfpso.constriction(4.1) == s.chi


def test_fpa_mantegna_sigma_is_0_696575_for_lambda_1_5():
    assert fpa.mantegna_sigma(1.5) == pytest.approx(0.696575, abs=1e-6)
    assert FPASettings().params()[2] == fpa.mantegna_sigma(1.5)


def test_kabc_default_limit_is_n_times_d_over_2_and_onlookers_are_n_minus_pf():
    settings = KABCSettings()
    rng = np.random.default_rng(0)
    X0 = rng.random((20, 16))
    state = kabc._init(X0, sphere(X0), settings.params(), rng)
    assert state[-1][0] == 30 * 16 / 2
    assert settings.params()[:2] == (20, 10)
    explicit = KABCSettings(limit=7)
    assert kabc._init(X0, sphere(X0), explicit.params(), rng)[-1][0] == 7


def test_cfpso_starts_at_rest_and_clamps_velocity_to_the_range_fraction():
    settings = CFPSOSettings(C1=20.0, C2=20.0, vmax_fraction=0.25)  # big pulls so the clamp binds
    lower, upper = box(3, 1.0)
    rng = np.random.default_rng(1)
    X0 = np.array([[-1.0, -1.0, -1.0], [1.0, 1.0, 1.0], [0.5, -0.5, 0.0]])
    state = cfpso._init(X0, sphere(X0), settings.params(), rng)
    np.testing.assert_array_equal(state[1], 0.0)
    U = cfpso._ask(state, lower, upper, settings.params(), 1, 10, rng)
    V = state[1]
    assert np.max(np.abs(V)) == pytest.approx(0.25 * 2.0)
    np.testing.assert_array_equal(U, X0 + V)


def test_cfpso_moves_unconditionally_but_keeps_the_best_memories():
    settings = CFPSOSettings()
    lower, upper = box(2, 1.0)
    rng = np.random.default_rng(2)
    X0 = np.array([[0.1, 0.1], [0.5, 0.5], [0.9, -0.9]])
    state = cfpso._init(X0, sphere(X0), settings.params(), rng)
    U = X0 + 10.0  # all worse
    cfpso._tell(state, U, sphere(U), settings.params(), 1, rng)
    np.testing.assert_array_equal(state[0], U)  # positions moved
    np.testing.assert_array_equal(state[2], X0)  # pbest kept
    assert state[4][0] == 0  # gbest: the particle at (0.1, 0.1)


def test_fpa_global_branch_only_leaves_the_best_flower_in_place():
    # p = 1 with "rand<p": every flower pollinates globally, x + L (g* - x), so g* itself stays.
    lower, upper = box(4, 5.0)
    rng = np.random.default_rng(4)
    X0 = rng.uniform(-5, 5, (10, 4))
    f0 = sphere(X0)
    for global_if, stays in (("rand<p", True), ("rand>p", False)):
        params = FPASettings(p=1.0, global_if=global_if).params()
        state = fpa._init(X0, f0, params, rng)
        U = fpa._ask(state, lower, upper, params, 1, 10, rng)
        best = int(np.argmin(f0))
        assert np.array_equal(U[best], X0[best]) == stays
        if not stays:
            # All local: x_i + eps (x_j - x_k) keeps every trial in the span of the flowers.
            assert np.all(np.abs(U) < 3 * 5.0)


def test_kabc_abandoned_source_gets_a_uniform_scout_accepted_even_if_worse():
    settings = KABCSettings(population=6, food_sources=4, limit=3)
    params = settings.params()
    lower, upper = box(2, 1.0)
    rng = np.random.default_rng(5)
    X0 = np.array([[0.0, 0.0], [0.1, 0.0], [0.0, 0.2], [0.3, 0.3]])
    state = kabc._init(X0, sphere(X0), params, rng)
    X, fX, fit, trial, source, scout, L = state
    trial[0] = 4  # > limit 3: source 0 (the optimum itself) is abandoned
    U = kabc._ask(state, lower, upper, params, 1, 10, rng)
    assert U.shape == (6, 2)
    assert list(scout) == [True, False, False, False]
    assert np.all((U[0] >= lower) & (U[0] <= upper))
    # Employed trials change one coordinate of their own source.
    for i in range(1, 4):
        assert np.sum(U[i] != X0[i]) <= 1
    assert np.all(source[:4] == np.arange(4))
    fU = sphere(U)
    fU[4:] = np.inf  # onlookers fail, so only the employed and scout trials count
    kabc._tell(state, U, fU, params, 1, rng)
    np.testing.assert_array_equal(X[0], U[0])  # worse than (0, 0) and accepted anyway
    assert trial[0] == 0
    assert fit[0] == pytest.approx(1.0 / (1.0 + fU[0]))


def test_kabc_onlookers_are_compared_against_the_source_after_its_employed_update():
    settings = KABCSettings(population=3, food_sources=2, limit=100)
    params = settings.params()
    rng = np.random.default_rng(6)
    X0 = np.array([[1.0, 1.0], [2.0, 2.0]])
    state = kabc._init(X0, sphere(X0), params, rng)
    X, fX, fit, trial, source, scout, L = state
    U = np.array([[0.5, 1.0], [2.0, 2.0], [0.8, 1.0]])  # employed improves 0; onlooker in between
    source[:] = [0, 1, 0]
    scout[:] = False
    trial[1] = 5
    kabc._tell(state, U, sphere(U), params, 1, rng)
    np.testing.assert_array_equal(X[0], [0.5, 1.0])  # the onlooker's 1.64 loses to 1.25
    assert trial[0] == 1  # employed success reset it, the onlooker's failure counts
    assert trial[1] == 0  # a tie (<=) is accepted


def test_kabc_fitness_is_1_over_1_plus_f_or_1_plus_abs_f():
    assert kabc._fitness(0.0) == 1.0
    assert kabc._fitness(3.0) == 0.25
    assert kabc._fitness(-2.0) == 3.0
    assert kabc._fitness(np.inf) == 0.0
    assert kabc._fitness(np.nan) == 0.0


# ---- SDE's operators, called directly --------------------------------------------------------


def _sde_state(X: np.ndarray, f: np.ndarray, params: tuple):
    return greedy_init(
        np.ascontiguousarray(X, dtype=np.float64), np.asarray(f, dtype=np.float64), params, np.random.default_rng(0)
    )


def _far_best_population(n: int, d: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    # Individual 0 is the best (by f) and sits at +100 in every coordinate, the others in [0, 1)^d.
    X = np.random.default_rng(seed).random((n, d))
    X[0] += 100.0
    f = np.arange(n, dtype=float)
    return X, f


def _mutant_candidates(X: np.ndarray, F: float) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """For every i, all rand/1 mutants (r1, r2, r3) and all best/2 mutants (r1..r4), rk distinct and != i."""
    n = X.shape[0]
    best = 0
    rand1, best2 = [], []
    for i in range(n):
        others = [r for r in range(n) if r != i]
        rand1.append(np.array([X[a] + F * (X[b] - X[c]) for a, b, c in permutations(others, 3)]))
        best2.append(
            np.array([X[best] + F * (X[a] - X[b]) + F * (X[c] - X[d]) for a, b, c, d in permutations(others, 4)])
        )
    return rand1, best2


def _branches(U: np.ndarray, rand1, best2) -> np.ndarray:
    """(N,) 1 where trial i is a best/2 mutant, 0 where a rand/1 one; fails if it is neither or both (CR = 1)."""
    out = np.empty(U.shape[0], dtype=int)
    for i, u in enumerate(U):
        is_rand1 = bool(np.any(np.all(np.abs(rand1[i] - u) <= 1e-9, axis=1)))
        is_best2 = bool(np.any(np.all(np.abs(best2[i] - u) <= 1e-9, axis=1)))
        assert is_rand1 != is_best2, f"trial {i} = {u} is {'both' if is_rand1 else 'neither'} rand/1 and best/2"
        out[i] = is_best2
    return out


def _best2_share(settings, g: int, calls: int = 300, seed: int = 0) -> float:
    X, f = _far_best_population(6, 3, seed=11)
    params = settings.params()
    state = _sde_state(X, f, params)
    rand1, best2 = _mutant_candidates(X, settings.F)
    lower, upper = box(3, 200.0)
    rng = np.random.default_rng(seed)
    gmax = int(settings.max_generations)
    shares = [_branches(sde._ask(state, lower, upper, params, g, gmax, rng), rand1, best2) for _ in range(calls)]
    return float(np.mean(shares))


def test_sde_best2_share_grows_from_0_at_g1_to_half_at_mid_run_to_1_at_gmax():
    # explore_first: best/2 while rand < G / Gmax (reconstruction §4), 300 calls x 6 trials each.
    settings = make_settings("sde", population=6, max_generations=1000, CR=1.0)
    assert _best2_share(settings, 1) < 0.01  # expected 0.001
    assert _best2_share(settings, 250) == pytest.approx(0.25, abs=0.05)
    assert _best2_share(settings, 500) == pytest.approx(0.5, abs=0.05)
    assert _best2_share(settings, 1000) == 1.0  # rand < 1 always


def test_sde_inverted_switch_uses_best2_early_and_rand1_at_gmax():
    settings = make_settings("sde", population=6, max_generations=1000, CR=1.0, switch="inverted")
    assert _best2_share(settings, 1) > 0.99
    assert _best2_share(settings, 500) == pytest.approx(0.5, abs=0.05)
    assert _best2_share(settings, 1000) == 0.0


@pytest.mark.parametrize("mutation", ["samdeco", "rand1", "best2"])
def test_sde_crossover_cr0_changes_exactly_one_coordinate_and_cr1_changes_all(mutation):
    rng = np.random.default_rng(3)
    X = rng.normal(size=(20, 6))
    lower, upper = box(6, 10.0)
    for CR, changed in ((0.0, 1), (1.0, 6)):
        params = make_settings("sde", population=20, CR=CR, F=0.5, mutation=mutation).params()
        state = _sde_state(X, sphere(X), params)
        for g in (1, 500, 1000):
            U = sde._ask(state, lower, upper, params, g, 1000, rng)
            np.testing.assert_array_equal(np.sum(U != X, axis=1), changed, err_msg=f"CR = {CR}, g = {g}")


def test_sde_rand1_trial_is_x_r1_plus_f_times_x_r2_minus_x_r3_with_distinct_partners_other_than_i():
    F = 0.7
    rng = np.random.default_rng(8)
    X = rng.normal(size=(6, 3))
    params = make_settings("sde", population=6, F=F, CR=1.0, mutation="rand1").params()
    state = _sde_state(X, sphere(X), params)
    lower, upper = box(3, 10.0)
    # every ordered triple of distinct indices of the whole population, i included (brute force)
    triples = list(permutations(range(6), 3))
    candidates = np.array([X[a] + F * (X[b] - X[c]) for a, b, c in triples])  # (120, 3)
    seen = [set() for _ in range(6)]
    for _ in range(400):
        U = sde._ask(state, lower, upper, params, 1, 10, rng)
        hits = np.all(np.abs(candidates[None] - U[:, None]) <= 1e-12, axis=2)  # (6, 120)
        for i in range(6):
            matches = [triples[t] for t in np.flatnonzero(hits[i])]
            assert len(matches) == 1, f"trial {i} = {U[i]} matches {matches}"
            assert i not in matches[0]
            seen[i].add(matches[0])
    # the partners are drawn from all 5 * 4 * 3 ordered triples of the others
    assert all(len(s) == 60 for s in seen)


def test_de_registered_algorithm_never_uses_best2_even_at_gmax():
    settings = make_settings("de", population=6, max_generations=100, CR=1.0)
    assert settings.mutation == "rand1" and get("de").ask is sde._ask
    X, f = _far_best_population(6, 3, seed=11)
    params = settings.params()
    state = _sde_state(X, f, params)
    rand1, best2 = _mutant_candidates(X, settings.F)
    lower, upper = box(3, 200.0)
    rng = np.random.default_rng(1)
    for g in (1, 50, 100):
        for _ in range(100):
            assert not _branches(sde._ask(state, lower, upper, params, g, 100, rng), rand1, best2).any()
