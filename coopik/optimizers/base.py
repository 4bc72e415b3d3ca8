"""The interface every optimizer shares: settings, result, registries and the two drivers.

An algorithm is three numba functions over a state tuple of arrays:

- ``init(X0, f0, params, rng) -> state``: the state from an evaluated initial population;
- ``ask(state, lower, upper, params, g, gmax, rng) -> U``: the next batch of trial points;
- ``tell(state, U, fU, params, g, rng)``: take the batch's objective values in.

Those functions are the algorithm's only implementation. Two drivers run them:

- a Python loop for any ``objective(X) -> (N,)`` callable; an objective that also has
  ``evaluate(X) -> (f, aux)`` and ``finished(x_best, f_best, aux_best) -> bool`` (a
  :class:`StoppingObjective`) stops by its own test and reports ``aux`` of the best point;
- a compiled loop (:func:`run_loop`, which each algorithm's one-line ``drive`` calls with its
  name) for an objective whose ``kernel`` attribute is an instance of a kernel type registered
  with :func:`register_objective`. The loop finds the objective's compiled functions from the
  numba type of the kernel, so every algorithm x objective pair is specialised and cached on
  disk by numba, and a whole run never leaves machine code.

This package knows no particular objective: a problem (e.g. :mod:`coopik.problem`) imports it
and registers its kernel. Both drivers track the best point seen and apply the same stop test,
so for a given seed they return the same numbers.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, fields
from typing import ClassVar, Protocol, runtime_checkable

import numpy as np
from numba import njit, types
from numba.core.errors import TypingError
from numba.extending import overload

from .. import paths as _paths
from ..exceptions import InputError, SettingsError

__all__ = [
    "OptimizerSettings",
    "OptimizeResult",
    "Optimizer",
    "CompiledObjective",
    "StoppingObjective",
    "register",
    "register_objective",
    "compiled_objective",
    "get",
    "names",
    "make_settings",
    "settings_from",
    "check_settings",
    "check_memory",
    "minimize",
    "as_generator",
    "as_seed",
    "greedy_init",
    "greedy_tell",
    "run_start",
    "run_step",
    "running",
    "run_loop",
    "objective_evaluate",
    "objective_finished",
    "objective_aux_size",
    "MAX_POPULATION",
    "MAX_GENERATIONS",
]

# Caps on the sizes a run allocates up front, so that a typo (population: 1000000000) is a
# SettingsError naming the field, not a MemoryError: the population is N x D numbers per
# array, the compiled driver's history Gmax + 1 numbers. minimize() also checks the estimate
# against the memory available (coopik.paths.available_memory).
MAX_POPULATION = 1_000_000  # N; the paper's is 30
MAX_GENERATIONS = 10_000_000  # Gmax; the paper's is 1000 (the history alone is then 80 MB)
_ARRAYS_PER_INDIVIDUAL = 6  # (N, D) arrays a run holds at once: population, trials, the algorithm's state, a temporary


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
        if self.population > MAX_POPULATION:
            raise SettingsError(
                f"'population' must be at most {MAX_POPULATION} "
                f"(coopik.optimizers.base.MAX_POPULATION), got {self.population}"
            )
        if isinstance(self.max_generations, bool) or not isinstance(self.max_generations, (int, np.integer)):
            raise SettingsError(f"'max_generations' must be an integer, got {self.max_generations!r}")
        if self.max_generations < 1:
            raise SettingsError(f"'max_generations' must be >= 1, got {self.max_generations}")
        if self.max_generations > MAX_GENERATIONS:
            raise SettingsError(
                f"'max_generations' must be at most {MAX_GENERATIONS} "
                f"(coopik.optimizers.base.MAX_GENERATIONS), got {self.max_generations}"
            )

    def _check_range(self, name: str, lo: float, hi: float, *, open_low: bool = False) -> None:
        value = getattr(self, name)
        if (
            isinstance(value, bool)
            or not isinstance(value, (int, float, np.floating, np.integer))
            or not np.isfinite(value)
        ):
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
    errors: np.ndarray | None = (
        None  # (aux_size,) the objective's auxiliary values at x (cooperative problem: e_k [m]); None for plain callables
    )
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
    drive: Callable  # the compiled loop with a registered objective kernel: ``return run_loop("<name>", ...)``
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


@dataclass(frozen=True)
class CompiledObjective:
    """One registered compiled objective: the kernel type it reads and its numba functions.

    All three functions are numba-compiled (``@njit``) and called from the compiled drivers.
    """

    kernel_type: type  # a typing.NamedTuple class: the data the functions read
    evaluate: (
        Callable  # evaluate(X (N, D), kernel, f_out (N,), aux_out (N, aux_size)): f(X) and per-individual aux values
    )
    finished: Callable  # finished(x_best (D,), f_best, aux_best (aux_size,), kernel) -> bool: the stop test
    aux_size: Callable  # aux_size(kernel) -> int: the number of auxiliary values per individual


_OBJECTIVES: dict[type, CompiledObjective] = {}


def register_objective(
    kernel_type: type, evaluate: Callable, finished: Callable, aux_size: Callable
) -> CompiledObjective:
    """Register the compiled objective that reads kernels of ``kernel_type``.

    Args:
        kernel_type: a ``typing.NamedTuple`` class; an objective whose ``kernel`` attribute is
            an instance of it runs on the compiled driver.
        evaluate: ``@njit evaluate(X, kernel, f_out, aux_out)``, filling f(X) (N,) and the
            auxiliary values (N, aux_size) (e.g. the position errors) of every individual.
        finished: ``@njit finished(x_best, f_best, aux_best, kernel) -> bool``, the stop test
            on the best point.
        aux_size: ``@njit aux_size(kernel) -> int``.

    The drivers compiled with these functions are cached on disk by numba, which checks only
    the drivers' own files; so the module that defines them must be listed in
    ``coopik._numba_cache._KERNEL_SOURCES`` (an edit there then starts a fresh cache).

    Returns:
        The registry entry.

    Raises:
        ValueError: ``kernel_type`` is not a NamedTuple class or is registered already.
    """
    # numba types a NamedTuple instance by its class, which the drivers look up below; a
    # plain tuple carries no class to look up.
    if not (isinstance(kernel_type, type) and issubclass(kernel_type, tuple) and hasattr(kernel_type, "_fields")):
        raise ValueError(f"kernel_type must be a typing.NamedTuple class, got {kernel_type!r}")
    if kernel_type in _OBJECTIVES:
        raise ValueError(f"an objective for kernel type {kernel_type.__qualname__} is registered already")
    entry = CompiledObjective(kernel_type, evaluate, finished, aux_size)
    _OBJECTIVES[kernel_type] = entry
    return entry


def compiled_objective(objective) -> CompiledObjective | None:
    """The registered compiled objective of ``objective.kernel``, or None (then the Python driver runs)."""
    return _OBJECTIVES.get(type(getattr(objective, "kernel", None)))


@runtime_checkable
class StoppingObjective(Protocol):
    """An objective with its own stop test, for the Python driver (e.g. a cooperative IK problem).

    ``evaluate`` returns ``(f (N,), aux (N, m))``; ``finished`` is the stop test on the best
    point with its f and aux row. A registered compiled objective should offer the same test
    here, so that both drivers agree (the Python driver runs when a callback is given).
    """

    def __call__(self, X: np.ndarray) -> np.ndarray: ...

    def evaluate(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]: ...

    def finished(self, x_best: np.ndarray, f_best: float, aux_best: np.ndarray) -> bool: ...


def check_memory(opt: Optimizer, settings: OptimizerSettings, dof: int) -> None:
    """Raise :class:`SettingsError` if a run of ``settings`` on ``dof`` variables cannot fit in memory.

    The estimate is :data:`_ARRAYS_PER_INDIVIDUAL` arrays of N x D float64 (N the larger of the
    population and the initial size) plus the history of Gmax + 1 values, against
    :func:`coopik.paths.available_memory` (no check where the system does not say, or below 64 MiB).
    """
    n = max(int(settings.population), int(opt.initial_size(settings)))
    population = 8 * (_ARRAYS_PER_INDIVIDUAL * n * dof + 4 * n)
    history = 8 * (int(settings.max_generations) + 1)
    need = population + history
    if need < 2**26:
        return
    available = _paths.available_memory()
    if available is None or need <= available:
        return
    field_name = "population" if population >= history else "max_generations"
    value = n if field_name == "population" else int(settings.max_generations)
    raise SettingsError(
        f"'{field_name}' {value} for {dof} variables needs about {_paths._bytes_text(need)} of memory, "
        f"more than the {_paths._bytes_text(available)} available; choose a smaller {field_name}"
    )


def check_settings(opt: Optimizer, settings) -> None:
    """Raise :class:`SettingsError` unless ``settings`` is an instance of ``opt``'s settings class."""
    if not isinstance(settings, opt.settings_class):
        raise SettingsError(
            f"settings for '{opt.name}' must be {opt.settings_class.__name__} (see coopik.optimizers.make_settings), "
            f"got {type(settings).__name__}"
        )


def settings_from(cls: type, algorithm: str, values: dict):
    """An instance of the settings dataclass ``cls`` of ``algorithm`` from keyword values, with a
    clear error for unknown keys (every settings class of the optimizers and solvers).
    """
    known = [f.name for f in fields(cls)]
    unknown = [k for k in values if k not in known]
    if unknown:
        raise SettingsError(f"unknown setting(s) {', '.join(unknown)} for '{algorithm}'; valid: {', '.join(known)}")
    return cls(**values)


def make_settings(algorithm: str, **values) -> OptimizerSettings:
    """Settings of ``algorithm`` from keyword values, with a clear error for unknown keys."""
    return settings_from(get(algorithm).settings_class, algorithm, values)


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
    if not (np.all(np.isfinite(lower)) and np.all(np.isfinite(upper)) and np.all(lower <= upper)):
        raise InputError(
            "bounds must be finite with lower <= upper in every coordinate (equal bounds fix a coordinate)"
        )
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
        objective: ``f(X) -> (N,)`` for a population X (N, D). An objective whose ``kernel``
            is of a type registered with :func:`register_objective` runs on the compiled
            driver (unless ``callback`` is given); a :class:`StoppingObjective` stops by its
            own test and reports its auxiliary values as ``errors``.
        bounds: ``(lower (D,), upper (D,))``; the initial population is uniform in it.
        algorithm: a name from :func:`names`.
        settings: that algorithm's settings (defaults when None).
        rng: seed or Generator; the same seed gives the same result.
        x0: optional point placed in the initial population.
        callback: ``callback(x_best, f_best, generation)`` after every generation; returning
            True stops the run (Python driver only).
        target: stop once the best objective is <= target (objectives without their own stop
            test only).

    Returns:
        The best point found and the run's statistics.

    Raises:
        InputError: bad bounds, x0 or objective output, or ``target`` given for an objective
            that has its own stop test.
    """
    opt = get(algorithm)
    settings = settings if settings is not None else opt.settings_class()
    check_settings(opt, settings)
    settings.validate()
    lower, upper = _check_bounds(bounds)
    check_memory(opt, settings, lower.size)  # before the population is drawn
    compiled = compiled_objective(objective)
    stopping = isinstance(objective, StoppingObjective)
    if target is not None and (compiled is not None or stopping):
        raise InputError("target applies to objectives without their own stop test; this objective stops by its own")
    rng = as_generator(rng)
    if x0 is not None:
        x0 = np.asarray(x0, dtype=np.float64)
        if x0.shape != lower.shape or not np.all(np.isfinite(x0)):
            raise InputError(f"x0 must be a finite vector of shape {lower.shape}, got {x0.shape}")
    X0 = _initial_population(lower, upper, opt.initial_size(settings), rng, x0)
    start = time.perf_counter()
    if compiled is not None and callback is None:
        result = _run_compiled(opt, objective.kernel, X0, lower, upper, settings, rng)
    else:
        result = _run_python(opt, objective, stopping, X0, lower, upper, settings, rng, callback, target)
    result.time = time.perf_counter() - start
    return result


def _run_python(opt, objective, stopping, X0, lower, upper, settings, rng, callback, target) -> OptimizeResult:
    params = settings.params()
    gmax = int(settings.max_generations)
    f0, aux0, nans = _evaluate(objective, stopping, X0)
    state = opt.init(X0, f0, params, rng)
    i = int(np.argmin(f0))
    best_x, best_f = X0[i].copy(), float(f0[i])
    best_aux = aux0[i].copy() if stopping else None
    history = [best_f]
    evaluations = X0.shape[0]

    def done() -> bool:
        if stopping:
            return bool(objective.finished(best_x, best_f, best_aux))
        return target is not None and best_f <= target

    g, stopped = 0, done()
    while not stopped and g < gmax:
        g += 1
        U = opt.ask(state, lower, upper, params, g, gmax, rng)
        fU, auxU, nansU = _evaluate(objective, stopping, U)
        opt.tell(state, U, fU, params, g, rng)
        evaluations += U.shape[0]
        nans += nansU
        k = int(np.argmin(fU))
        if fU[k] < best_f:
            best_x, best_f = U[k].copy(), float(fU[k])
            if stopping:
                best_aux = auxU[k].copy()
        history.append(best_f)
        stopped = done()
        if callback is not None and callback(best_x.copy(), best_f, g):
            break
    message = "stop test met" if stopped else "generation budget used"
    if nans == evaluations:  # the best point is then an arbitrary one, whatever the stop test says of it
        stopped, message = False, f"the objective returned NaN for every point ({evaluations} evaluations)"
    return OptimizeResult(best_x, best_f, g, evaluations, bool(stopped), np.array(history), best_aux, message=message)


def _evaluate(objective, stopping: bool, X) -> tuple[np.ndarray, np.ndarray | None, int]:
    """``(f, aux, number of NaN values in f)``, NaN replaced by inf in f."""
    f, aux = objective.evaluate(X) if stopping else (objective(X), None)
    f = np.asarray(f, dtype=np.float64)
    if f.shape != (X.shape[0],):
        raise InputError(f"the objective must return shape ({X.shape[0]},) for X of shape {X.shape}, got {f.shape}")
    # NaN would never lose a comparison and poison the population; treat it as worst.
    nan = np.isnan(f)
    return np.where(nan, np.inf, f), aux, int(nan.sum())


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


# ---- the compiled drivers ------------------------------------------------------------------
#
# objective_evaluate / objective_finished / objective_aux_size are generic entry points that
# numba resolves, at compile time, to the functions registered for the kernel's NamedTuple
# class; run_start, run_step and run_loop are written once against them.


def _registered(kernel) -> CompiledObjective:
    # ``kernel`` is a numba type here; a NamedTuple type knows the Python class it came from.
    entry = _OBJECTIVES.get(getattr(kernel, "instance_class", None))
    if entry is None:
        raise TypingError(f"no compiled objective is registered for a kernel of type {kernel} (see register_objective)")
    return entry


def objective_evaluate(X, kernel, f_out, aux_out):
    """f(X) into ``f_out`` (N,) and aux values into ``aux_out`` (N, m) by the objective registered for ``kernel``.

    Callable from compiled code only.
    """
    raise TypeError("objective_evaluate is called from numba-compiled code only")


def objective_finished(x_best, f_best, aux_best, kernel):
    """The stop test of the objective registered for ``kernel``. Callable from compiled code only."""
    raise TypeError("objective_finished is called from numba-compiled code only")


def objective_aux_size(kernel):
    """Auxiliary values per individual of the objective registered for ``kernel``. Compiled code only."""
    raise TypeError("objective_aux_size is called from numba-compiled code only")


@overload(objective_evaluate, jit_options={"cache": True, "nogil": True})
def _objective_evaluate(X, kernel, f_out, aux_out):
    evaluate = _registered(kernel).evaluate

    def impl(X, kernel, f_out, aux_out):
        evaluate(X, kernel, f_out, aux_out)

    return impl


@overload(objective_finished, jit_options={"cache": True, "nogil": True})
def _objective_finished(x_best, f_best, aux_best, kernel):
    finished = _registered(kernel).finished

    def impl(x_best, f_best, aux_best, kernel):
        return finished(x_best, f_best, aux_best, kernel)

    return impl


@overload(objective_aux_size, jit_options={"cache": True, "nogil": True})
def _objective_aux_size(kernel):
    aux_size = _registered(kernel).aux_size

    def impl(kernel):
        return aux_size(kernel)

    return impl


@njit(cache=True, nogil=True)
def run_start(X0, kernel, gmax):
    """Evaluate the initial population; return ``(f0, track)`` for :func:`run_step`.

    ``track = (best_x (D,), best_f (1,), best_aux (m,), history (gmax + 1,), counters (3,))``
    with counters = (generation, evaluations, stopped).
    """
    f0 = np.empty(X0.shape[0])
    aux0 = np.empty((X0.shape[0], objective_aux_size(kernel)))
    objective_evaluate(X0, kernel, f0, aux0)
    i = np.argmin(f0)
    best_f = np.full(1, f0[i])
    history = np.empty(gmax + 1)
    history[0] = f0[i]
    counters = np.zeros(3, dtype=np.int64)
    counters[1] = X0.shape[0]
    counters[2] = objective_finished(X0[i], f0[i], aux0[i], kernel)
    return f0, (X0[i].copy(), best_f, aux0[i].copy(), history, counters)


@njit(cache=True, nogil=True)
def run_step(U, kernel, track):
    """Evaluate a batch ``U``, update the best point and the stop flag; return f(U)."""
    best_x, best_f, best_aux, history, counters = track
    fU = np.empty(U.shape[0])
    auxU = np.empty((U.shape[0], best_aux.shape[0]))
    objective_evaluate(U, kernel, fU, auxU)
    counters[0] += 1
    counters[1] += U.shape[0]
    k = np.argmin(fU)
    if fU[k] < best_f[0]:
        best_x[:] = U[k]
        best_f[0] = fU[k]
        best_aux[:] = auxU[k]
    history[counters[0]] = best_f[0]
    counters[2] = objective_finished(best_x, best_f[0], best_aux, kernel)
    return fU


@njit(cache=True, nogil=True)
def running(track, gmax):
    """Whether a compiled run goes on (numba-compatible; used inside the drivers)."""
    return track[4][2] == 0 and track[4][0] < gmax


def run_loop(name, X0, lower, upper, params, gmax, rng, kernel):
    """The compiled generation loop of the registered algorithm ``name`` (a string constant).

    Callable from compiled code only: each algorithm's ``drive`` is one line,
    ``return run_loop("<name>", X0, lower, upper, params, gmax, rng, kernel)``, which numba
    specialises for that algorithm's ``init``/``ask``/``tell`` and the objective registered for
    ``kernel``'s type, and caches on disk (a loop built in Python from a closure over the
    three functions would be compiled anew in every process).
    """
    raise TypeError("run_loop is called from numba-compiled code only")


@overload(run_loop, jit_options={"cache": True, "nogil": True})
def _run_loop(name, X0, lower, upper, params, gmax, rng, kernel):
    if not isinstance(name, types.StringLiteral):
        return None
    opt = _REGISTRY[name.literal_value]
    init, ask, tell = opt.init, opt.ask, opt.tell

    def loop(name, X0, lower, upper, params, gmax, rng, kernel):
        f0, track = run_start(X0, kernel, gmax)
        state = init(X0, f0, params, rng)
        while running(track, gmax):
            g = track[4][0] + 1
            U = ask(state, lower, upper, params, g, gmax, rng)
            tell(state, U, run_step(U, kernel, track), params, g, rng)
        return track

    return loop


def _run_compiled(opt, kernel, X0, lower, upper, settings, rng) -> OptimizeResult:
    try:
        best_x, best_f, best_aux, history, counters = opt.drive(
            X0, lower, upper, settings.params(), int(settings.max_generations), rng, kernel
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
    return OptimizeResult(
        best_x,
        float(best_f[0]),
        g,
        evaluations,
        bool(stopped),
        history[: g + 1],
        best_aux,
        message="stop test met" if stopped else "generation budget used",
    )
