"""The compiled generation loop: one algorithm's ask/tell on one registered objective, in machine code.

Each algorithm's ``drive`` is one line, ``return run_loop("<name>", X0, lower, upper, params,
gmax, rng, kernel)``; numba specialises :func:`run_loop` for that algorithm's
``init``/``ask``/``tell`` (looked up in the registry by the name, a string constant) and for
the objective registered for the kernel's type (:mod:`coopik.optimizers.objective`), and
caches every pair on disk. :func:`run_start` and :func:`run_step` track the best point and
the stop test exactly as the Python driver does, so both return the same numbers.
"""

from __future__ import annotations

import numpy as np
from numba import njit, types
from numba.extending import overload

from coopik.optimizers.objective import objective_aux_size, objective_evaluate, objective_finished
from coopik.optimizers.registry import get

__all__ = ["run_start", "run_step", "running", "run_loop"]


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


@overload(run_loop, jit_options={"cache": True, "nogil": True})  # type: ignore[typeddict-unknown-key]  # numba's stub omits the cache option
def _run_loop(name, X0, lower, upper, params, gmax, rng, kernel):
    if not isinstance(name, types.StringLiteral):
        return None
    opt = get(name.literal_value)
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
