"""minimize: a registered algorithm on any objective, by the compiled loop or the Python loop.

:func:`minimize` checks the settings, bounds and x0, draws the initial population (paper
eq. 23) and runs the generations: on the compiled loop
(:mod:`coopik.optimizers.compiled_loop`) for an objective whose kernel type is registered
(:func:`~coopik.optimizers.objective.register_objective`) and no callback, otherwise on the
Python loop here, which calls the same ``init``/``ask``/``tell``. A
:class:`~coopik.optimizers.objective.StoppingObjective` stops by its own test and reports its
auxiliary values. Both loops track the best point and apply the stop test alike, so for a
given seed they return the same numbers.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from coopik._core.seeds import as_generator
from coopik.exceptions import InputError
from coopik.optimizers.base import OptimizeResult, OptimizerSettings, check_memory, check_settings
from coopik.optimizers.objective import StoppingObjective, compiled_objective
from coopik.optimizers.registry import get

__all__ = ["minimize"]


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
        raise InputError("bounds must be a pair (lower, upper) of arrays of the same length", name="bounds") from None
    if lower.ndim != 1 or lower.shape != upper.shape or lower.size == 0:
        raise InputError(
            f"bounds must be two 1-D arrays of the same length, got {lower.shape} and {upper.shape}", name="bounds"
        )
    if not (np.all(np.isfinite(lower)) and np.all(np.isfinite(upper)) and np.all(lower <= upper)):
        raise InputError(
            "bounds must be finite with lower <= upper in every coordinate (equal bounds fix a coordinate)",
            name="bounds",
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
        raise InputError(
            "target applies to objectives without their own stop test; this objective stops by its own", name="target"
        )
    rng = as_generator(rng)
    if x0 is not None:
        x0 = np.asarray(x0, dtype=np.float64)
        if x0.shape != lower.shape or not np.all(np.isfinite(x0)):
            raise InputError(f"x0 must be a finite vector of shape {lower.shape}, got {x0.shape}", name="x0")
    X0 = _initial_population(lower, upper, opt.initial_size(settings), rng, x0)
    start = time.perf_counter()
    if compiled is not None and callback is None:
        result = _run_compiled(opt, objective.kernel, X0, lower, upper, settings, rng)  # type: ignore[attr-defined]  # a compiled objective has a kernel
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
    best_aux = aux0[i].copy() if stopping else None  # type: ignore[index]  # aux0 is an array when stopping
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
                best_aux = auxU[k].copy()  # type: ignore[index]  # auxU is an array when stopping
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
        raise InputError(
            f"the objective must return shape ({X.shape[0]},) for X of shape {X.shape}, got {f.shape}", name="objective"
        )
    # NaN would never lose a comparison and poison the population; treat it as worst.
    nan = np.isnan(f)
    return np.where(nan, np.inf, f), aux, int(nan.sum())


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
