"""The interface every optimizer shares: settings, result, registry and the two drivers.

An algorithm is three numba functions over a state tuple of arrays:

- ``init(X0, f0, params, rng) -> state``: the state from an evaluated initial population;
- ``ask(state, lower, upper, params, g, gmax, rng) -> U``: the next batch of trial points;
- ``tell(state, U, fU, params, g, rng)``: take the batch's objective values in.

Those functions are the algorithm's only implementation. Two drivers run them: a Python
loop for any ``objective(X) -> (N,)`` callable, and a compiled loop (:func:`run_loop`, which
each algorithm's one-line ``drive`` calls with its name) that calls the cooperative objective
kernel (:mod:`coopik.problem`) directly, used when the objective is a
:class:`~coopik.problem.CooperativeIKProblem`. Both track the best point seen and apply the
same stop test, so for a given seed they return the same numbers.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field, fields
from typing import Callable, ClassVar

import numpy as np
from numba import njit, types
from numba.extending import overload

from ..exceptions import InputError, SettingsError
from ..problem import evaluate_population, problem_bounds, stop_test

__all__ = [
    "OptimizerSettings",
    "OptimizeResult",
    "Optimizer",
    "register",
    "get",
    "names",
    "make_settings",
    "check_settings",
    "minimize",
    "as_generator",
    "as_seed",
    "greedy_init",
    "greedy_tell",
    "run_start",
    "run_step",
    "running",
    "run_loop",
]


@dataclass
class OptimizerSettings:
    """Settings every algorithm has; each algorithm's dataclass adds its own."""

    population: int = 30  # N, individuals evaluated per generation
    max_generations: int = 1000  # Gmax, the generation budget

    min_population: ClassVar[int] = 2

    def __post_init__(self):
        self.validate()

    def validate(self) -> None:
        """Raise :class:`SettingsError` for a value out of range (names the field)."""
        if isinstance(self.population, bool) or not isinstance(self.population, (int, np.integer)):
            raise SettingsError(f"'population' must be an integer, got {self.population!r}")
        if self.population < self.min_population:
            raise SettingsError(
                f"'population' must be at least {self.min_population} for {type(self).__name__}, got {self.population}"
            )
        if isinstance(self.max_generations, bool) or not isinstance(self.max_generations, (int, np.integer)):
            raise SettingsError(f"'max_generations' must be an integer, got {self.max_generations!r}")
        if self.max_generations < 1:
            raise SettingsError(f"'max_generations' must be >= 1, got {self.max_generations}")

    def _check_range(self, name: str, lo: float, hi: float, *, open_low: bool = False) -> None:
        value = getattr(self, name)
        if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)) or not np.isfinite(value):
            raise SettingsError(f"'{name}' must be a number in [{lo}, {hi}], got {value!r}")
        if (value <= lo if open_low else value < lo) or value > hi:
            bracket = "(" if open_low else "["
            raise SettingsError(f"'{name}' must be in {bracket}{lo}, {hi}], got {value}")

    def _check_choice(self, name: str, choices: tuple[str, ...]) -> None:
        value = getattr(self, name)
        if value not in choices:
            raise SettingsError(f"'{name}' must be one of {', '.join(choices)}, got {value!r}")

    def params(self) -> tuple:
        """The algorithm's parameters as a flat tuple for its numba functions."""
        return ()

    def to_dict(self) -> dict:
        """The settings as a plain dict (for summaries)."""
        return asdict(self)


@dataclass
class OptimizeResult:
    """What a run of an optimizer found."""

    x: np.ndarray  # (D,) best point [m or rad]
    fun: float  # objective at x
    generations: int  # generations run (0: the initial population already met the stop test)
    evaluations: int  # objective evaluations, counting the initial population
    found: bool  # the stop test held at x (for the cooperative problem: every e_k below tolerance)
    history: np.ndarray = field(repr=False)  # (generations + 1,) best objective after each generation
    errors: np.ndarray | None = None  # (n_ee,) position errors at x [m] (cooperative problem only)
    time: float = 0.0  # wall time of the run [s]
    message: str = ""


@dataclass(frozen=True)
class Optimizer:
    """One registered algorithm: its settings class and its three numba functions."""

    name: str
    settings_class: type[OptimizerSettings]
    init: Callable
    ask: Callable
    tell: Callable
    drive: Callable  # the compiled loop with the cooperative objective: ``return run_loop("<name>", ...)``
    summary: str
    initial_size: Callable[[OptimizerSettings], int] = lambda s: s.population


_REGISTRY: dict[str, Optimizer] = {}


def register(optimizer: Optimizer) -> Optimizer:
    """Add an algorithm to the registry (name must be new)."""
    if optimizer.name in _REGISTRY:
        raise ValueError(f"optimizer '{optimizer.name}' is registered already")
    _REGISTRY[optimizer.name] = optimizer
    return optimizer


def names() -> list[str]:
    """Registered algorithm names, e.g. ``["sde", "de", "cfpso", "fpa", "kabc"]``."""
    return list(_REGISTRY)


def get(name: str) -> Optimizer:
    """The registered algorithm ``name`` (raises :class:`SettingsError` listing the valid names)."""
    try:
        return _REGISTRY[name]
    except (KeyError, TypeError):
        raise SettingsError(f"unknown algorithm '{name}'; choose one of {', '.join(_REGISTRY)}") from None


def check_settings(opt: Optimizer, settings) -> None:
    """Raise :class:`SettingsError` unless ``settings`` is an instance of ``opt``'s settings class."""
    if not isinstance(settings, opt.settings_class):
        raise SettingsError(
            f"settings for '{opt.name}' must be {opt.settings_class.__name__} (see coopik.optimizers.make_settings), "
            f"got {type(settings).__name__}"
        )


def make_settings(algorithm: str, **values) -> OptimizerSettings:
    """Settings of ``algorithm`` from keyword values, with a clear error for unknown keys."""
    cls = get(algorithm).settings_class
    known = [f.name for f in fields(cls)]
    unknown = [k for k in values if k not in known]
    if unknown:
        raise SettingsError(f"unknown setting(s) {', '.join(unknown)} for '{algorithm}'; valid: {', '.join(known)}")
    return cls(**values)


def _check_seed(rng) -> None:
    if isinstance(rng, bool) or not isinstance(rng, (int, np.integer)) or rng < 0:
        raise InputError(f"rng must be a seed (an int >= 0), a numpy.random.Generator or None, got {rng!r}")


def as_generator(rng: np.random.Generator | int | None) -> np.random.Generator:
    """A ``numpy.random.Generator`` from a seed (int >= 0), a Generator or None (fresh entropy)."""
    if isinstance(rng, np.random.Generator):
        return rng
    if rng is not None:
        _check_seed(rng)
    return np.random.default_rng(rng)


def as_seed(rng: np.random.Generator | int | None) -> int:
    """An int seed that reproduces a run: the seed itself, one drawn from a Generator, or fresh entropy."""
    if isinstance(rng, np.random.Generator):
        return int(rng.integers(0, 2**63))
    if rng is None:
        return int(np.random.SeedSequence().entropy % 2**63)
    _check_seed(rng)
    return int(rng)


def _initial_population(lower, upper, n: int, rng: np.random.Generator, x0) -> np.ndarray:
    # Eq. 23: uniform in the bounds; an optional x0 takes the first slot.
    X = lower + rng.random((n, lower.size)) * (upper - lower)
    if x0 is not None:
        X[0] = x0
    return X


def _check_bounds(bounds) -> tuple[np.ndarray, np.ndarray]:
    try:
        lower, upper = (np.ascontiguousarray(b, dtype=np.float64) for b in bounds)
    except (TypeError, ValueError):
        raise InputError("bounds must be a pair (lower, upper) of arrays of the same length") from None
    if lower.ndim != 1 or lower.shape != upper.shape or lower.size == 0:
        raise InputError(f"bounds must be two 1-D arrays of the same length, got {lower.shape} and {upper.shape}")
    if not (np.all(np.isfinite(lower)) and np.all(np.isfinite(upper)) and np.all(lower < upper)):
        raise InputError("bounds must be finite with lower < upper in every coordinate")
    return lower, upper


def minimize(
    objective: Callable[[np.ndarray], np.ndarray],
    bounds: tuple[np.ndarray, np.ndarray],
    *,
    algorithm: str = "sde",
    settings: OptimizerSettings | None = None,
    rng: np.random.Generator | int | None = None,
    x0: np.ndarray | None = None,
    callback: Callable[[np.ndarray, float, int], bool | None] | None = None,
    target: float | None = None,
) -> OptimizeResult:
    """Minimise ``objective`` over the box ``bounds`` with a registered algorithm.

    Args:
        objective: ``f(X) -> (N,)`` for a population X (N, D). A
            :class:`~coopik.problem.CooperativeIKProblem` runs on the compiled driver and
            stops by the problem's stop rule.
        bounds: ``(lower (D,), upper (D,))``; the initial population is uniform in it.
        algorithm: a name from :func:`names`.
        settings: that algorithm's settings (defaults when None).
        rng: seed or Generator; the same seed gives the same result.
        x0: optional point placed in the initial population.
        callback: ``callback(x_best, f_best, generation)`` after every generation; returning
            True stops the run (Python driver only).
        target: stop once the best objective is <= target (generic objectives only).

    Returns:
        The best point found and the run's statistics.
    """
    opt = get(algorithm)
    settings = settings if settings is not None else opt.settings_class()
    check_settings(opt, settings)
    settings.validate()
    lower, upper = _check_bounds(bounds)
    rng = as_generator(rng)
    if x0 is not None:
        x0 = np.asarray(x0, dtype=np.float64)
        if x0.shape != lower.shape or not np.all(np.isfinite(x0)):
            raise InputError(f"x0 must be a finite vector of shape {lower.shape}, got {x0.shape}")
    X0 = _initial_population(lower, upper, opt.initial_size(settings), rng, x0)
    start = time.perf_counter()
    if hasattr(objective, "kernel_args") and callback is None:
        result = _run_compiled(opt, objective, X0, lower, upper, settings, rng)
    else:
        result = _run_python(opt, objective, X0, lower, upper, settings, rng, callback, target)
    result.time = time.perf_counter() - start
    return result


def _run_python(opt, objective, X0, lower, upper, settings, rng, callback, target) -> OptimizeResult:
    params = settings.params()
    gmax = int(settings.max_generations)
    f0 = _evaluate(objective, X0)
    state = opt.init(X0, f0, params, rng)
    i = int(np.argmin(f0))
    best_x, best_f = X0[i].copy(), float(f0[i])
    history = [best_f]
    evaluations = X0.shape[0]
    problem_stop = getattr(objective, "stop_args", None)

    def done() -> bool:
        if problem_stop is not None:
            return objective.is_solution(best_x)
        return target is not None and best_f <= target

    g, stopped = 0, done()
    while not stopped and g < gmax:
        g += 1
        U = opt.ask(state, lower, upper, params, g, gmax, rng)
        fU = _evaluate(objective, U)
        opt.tell(state, U, fU, params, g, rng)
        evaluations += U.shape[0]
        k = int(np.argmin(fU))
        if fU[k] < best_f:
            best_x, best_f = U[k].copy(), float(fU[k])
        history.append(best_f)
        stopped = done()
        if callback is not None and callback(best_x.copy(), best_f, g):
            break
    errors = objective.errors(best_x)[0] if problem_stop is not None else None
    return OptimizeResult(best_x, best_f, g, evaluations, bool(stopped), np.array(history), errors,
                          message="stop test met" if stopped else "generation budget used")  # fmt: skip


def _evaluate(objective, X) -> np.ndarray:
    f = np.asarray(objective(X), dtype=np.float64)
    if f.shape != (X.shape[0],):
        raise InputError(f"the objective must return shape ({X.shape[0]},) for X of shape {X.shape}, got {f.shape}")
    # NaN would never lose a comparison and poison the population; treat it as worst.
    return np.where(np.isnan(f), np.inf, f)


@njit(cache=True, nogil=True)
def greedy_init(X0, f0, params, rng):
    """State of a population with greedy one-to-one replacement: ``(X, f, best index (1,))``."""
    best = np.zeros(1, dtype=np.int64)
    best[0] = np.argmin(f0)
    return X0.copy(), f0.copy(), best


@njit(cache=True, nogil=True)
def greedy_tell(state, U, fU, params, g, rng):
    """Greedy selection (paper eq. 21): trial i replaces individual i if it is no worse."""
    X, f, best = state
    for i in range(X.shape[0]):
        if fU[i] <= f[i]:
            X[i] = U[i]
            f[i] = fU[i]
    best[0] = np.argmin(f)


# The compiled drivers: run_loop below, built from these shared kernels.


@njit(cache=True, nogil=True)
def run_start(X0, prob, gmax, tolerance, rule, strict):
    """Evaluate the initial population; return ``(f0, track)`` for :func:`run_step`.

    ``track = (best_x (D,), best_f (1,), best_e (n_ee,), history (gmax + 1,), counters (3,))``
    with counters = (generation, evaluations, stopped).
    """
    lower, upper, n_ee = problem_bounds(prob)
    f0 = np.empty(X0.shape[0])
    e0 = np.empty((X0.shape[0], n_ee))
    evaluate_population(X0, prob, f0, e0)
    i = np.argmin(f0)
    best_f = np.full(1, f0[i])
    history = np.empty(gmax + 1)
    history[0] = f0[i]
    counters = np.zeros(3, dtype=np.int64)
    counters[1] = X0.shape[0]
    counters[2] = stop_test(X0[i], f0[i], e0[i], lower, upper, tolerance, rule, strict)
    return f0, (X0[i].copy(), best_f, e0[i].copy(), history, counters)


@njit(cache=True, nogil=True)
def run_step(U, prob, track, tolerance, rule, strict):
    """Evaluate a batch ``U``, update the best point and the stop flag; return f'(U)."""
    best_x, best_f, best_e, history, counters = track
    lower, upper, n_ee = problem_bounds(prob)
    fU = np.empty(U.shape[0])
    eU = np.empty((U.shape[0], n_ee))
    evaluate_population(U, prob, fU, eU)
    counters[0] += 1
    counters[1] += U.shape[0]
    k = np.argmin(fU)
    if fU[k] < best_f[0]:
        best_x[:] = U[k]
        best_f[0] = fU[k]
        best_e[:] = eU[k]
    history[counters[0]] = best_f[0]
    counters[2] = stop_test(best_x, best_f[0], best_e, lower, upper, tolerance, rule, strict)
    return fU


@njit(cache=True, nogil=True)
def running(track, gmax):
    """Whether a compiled run goes on (numba-compatible; used inside the drivers)."""
    return track[4][2] == 0 and track[4][0] < gmax


def run_loop(name, X0, lower, upper, params, gmax, rng, prob, tolerance, rule, strict):
    """The compiled generation loop of the registered algorithm ``name`` (a string constant).

    Callable from compiled code only: each algorithm's ``drive`` is one line,
    ``return run_loop("<name>", ...)``, which numba specialises for that algorithm's
    ``init``/``ask``/``tell`` and caches on disk (a loop built in Python from a closure over the
    three functions would be compiled anew in every process).
    """
    raise TypeError("run_loop is called from numba-compiled code only")


@overload(run_loop, jit_options={"cache": True, "nogil": True})
def _run_loop(name, X0, lower, upper, params, gmax, rng, prob, tolerance, rule, strict):
    if not isinstance(name, types.StringLiteral):
        return None
    opt = _REGISTRY[name.literal_value]
    init, ask, tell = opt.init, opt.ask, opt.tell

    def loop(name, X0, lower, upper, params, gmax, rng, prob, tolerance, rule, strict):
        f0, track = run_start(X0, prob, gmax, tolerance, rule, strict)
        state = init(X0, f0, params, rng)
        while running(track, gmax):
            g = track[4][0] + 1
            U = ask(state, lower, upper, params, g, gmax, rng)
            tell(state, U, run_step(U, prob, track, tolerance, rule, strict), params, g, rng)
        return track

    return loop


def _run_compiled(opt, problem, X0, lower, upper, settings, rng) -> OptimizeResult:
    try:
        best_x, best_f, best_e, history, counters = opt.drive(
            X0, lower, upper, settings.params(), int(settings.max_generations), rng, problem.kernel_args, *problem.stop_args
        )
    except SystemError as err:
        # Ctrl+C inside compiled code surfaces as a chain of "returned a result with an exception set"
        cause: BaseException | None = err
        while cause is not None:
            if isinstance(cause, KeyboardInterrupt):
                raise KeyboardInterrupt from None
            cause = cause.__cause__ or cause.__context__
        raise
    g, evaluations, stopped = (int(c) for c in counters)
    return OptimizeResult(best_x, float(best_f[0]), g, evaluations, bool(stopped), history[: g + 1], best_e,
                          message="stop test met" if stopped else "generation budget used")  # fmt: skip
