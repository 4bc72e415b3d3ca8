"""Artificial bee colony with the paper's KABC split (reconstruction.md section 6.3).

**An approximation of KABC.** The paper's baseline is KABC (El-Sherbiny, Elhosseini & Haikal,
Applied Soft Computing 73 (2018) 24-38). That text could not be obtained, so the change that
turns ABC into KABC is unknown. This module is basic ABC (Karaboga & Basturk 2007) with the
paper's parameters: Pf = 20 employed bees (= food sources), Po = N - Pf = 10 onlookers, and
the stagnation limit L = N D / 2 (240 for N = 30, D = 16).

The operators of basic ABC:

- fitness ``fit = 1 / (1 + f')`` if f' >= 0, else ``1 + |f'|``;
- move of source i: ``v_ij = x_ij + phi (x_ij - x_kj)`` on one random dimension j, with a
  random source k != i and phi ~ U[-1, 1]; greedy replacement (``<=``); the source's trial
  counter is reset on success and incremented on failure;
- employed bees make one move per source; onlookers choose sources by roulette on fitness
  (p_i = fit_i / sum fit) and make the same move;
- a source whose counter exceeds L is abandoned and a scout replaces it with a uniform point.

Batched form, so that one generation is one batch of Pf + Po = N evaluations like the other
algorithms:

- ``ask`` builds the Pf employed trials (one per source) and the Po onlooker trials together.
  The onlookers pick sources by roulette on the fitness *before* this generation's employed
  update, and move from the sources' values before it.
- ``tell`` applies greedy replacement trial by trial, employed trials first and then the
  onlooker trials in order, each compared against its source's *current* value (which may
  already have been replaced in this generation), and updates the trial counters.
- The scout phase is folded into the next ``ask``: for a source whose counter exceeds L, the
  employed trial is a fresh uniform point in the bounds (eq. 23), which ``tell`` accepts
  unconditionally and whose counter it resets. Every such source is scouted (basic ABC's code
  scouts only the most stagnant one per cycle; with L = 240 two rarely coincide).

The initial population is the Pf food sources (``initial_size``), so a run costs
Pf + G N evaluations.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numba import njit

from coopik.exceptions import SettingsError
from coopik.optimizers.base import OptimizerSettings
from coopik.optimizers.compiled_loop import run_loop
from coopik.optimizers.registry import Optimizer, register

__all__ = ["KABCSettings"]


def _is_int(value) -> bool:
    return not isinstance(value, bool) and isinstance(value, (int, np.integer))


@dataclass
class KABCSettings(OptimizerSettings):
    """KABC (basic ABC) settings (paper defaults: N = 30, Gmax = 1000, Pf = 20, L = N D / 2)."""

    food_sources: int = (
        20  # Pf, employed bees = food sources, an integer in [2, population]; Po = population - Pf onlookers
    )
    limit: int | None = (
        None  # L, trials without improvement before a source is abandoned, an integer >= 1; None: N D / 2
    )

    min_population: ClassVar[int] = 2  # a move needs a partner source k != i

    def validate(self) -> None:
        """Raise :class:`SettingsError` for a value out of range (names the field)."""
        super().validate()
        if not _is_int(self.food_sources) or self.food_sources < 2:
            raise SettingsError(f"'food_sources' must be an integer >= 2, got {self.food_sources!r}")
        if self.food_sources > self.population:
            raise SettingsError(
                f"'food_sources' ({self.food_sources}) must not exceed 'population' ({self.population}): "
                "the onlookers are population - food_sources"
            )
        if self.limit is not None and (not _is_int(self.limit) or self.limit < 1):
            raise SettingsError(f"'limit' must be an integer >= 1 or None (N D / 2), got {self.limit!r}")

    def params(self) -> tuple:
        """``(food_sources, onlookers, limit)`` for the numba functions."""
        # A negative limit tells the kernel to use N D / 2, since D is only known there.
        limit = -1.0 if self.limit is None else float(self.limit)
        return (int(self.food_sources), int(self.population) - int(self.food_sources), limit)


@njit(cache=True, nogil=True)
def _fitness(f):
    if f >= 0.0:
        return 1.0 / (1.0 + f)
    if f < 0.0:
        return 1.0 + abs(f)
    return 0.0  # NaN: never chosen by the roulette


@njit(cache=True, nogil=True)
def _init(X0, f0, params, rng):
    Pf, Po, limit = params
    D = X0.shape[1]
    L = np.empty(1)
    L[0] = (Pf + Po) * D / 2.0 if limit < 0.0 else limit
    fit = np.empty(Pf)
    for i in range(Pf):
        fit[i] = _fitness(f0[i])
    trial = np.zeros(Pf, dtype=np.int64)
    source = np.zeros(Pf + Po, dtype=np.int64)  # the source each trial of the batch belongs to
    scout = np.zeros(Pf, dtype=np.bool_)  # this batch's employed trial of the source is a scout
    return X0.copy(), f0.copy(), fit, trial, source, scout, L


@njit(cache=True, nogil=True)
def _move(X, s, u_j, u_k, u_phi, out):
    # v_sj = x_sj + phi (x_sj - x_kj) on one dimension j, k != s by skipping over s.
    Pf, D = X.shape
    out[:] = X[s]
    j = int(u_j * D)
    k = int(u_k * (Pf - 1))
    if k >= s:
        k += 1
    phi = 2.0 * u_phi - 1.0
    out[j] = X[s, j] + phi * (X[s, j] - X[k, j])


@njit(cache=True, nogil=True)
def _ask(state, lower, upper, params, g, gmax, rng):
    X, fX, fit, trial, source, scout, L = state
    Pf, Po, limit = params
    D = X.shape[1]
    U = np.empty((Pf + Po, D))
    # One bulk draw per generation: per trial (roulette, j, k, phi); employed rows ignore the
    # roulette column, so every generation draws the same count.
    u = rng.random((Pf + Po, 4))
    n_scouts = 0
    for i in range(Pf):
        scout[i] = trial[i] > L[0]
        n_scouts += scout[i]
    fresh = rng.random((n_scouts, D)) if n_scouts > 0 else np.empty((0, D))
    m = 0
    for i in range(Pf):
        source[i] = i
        if scout[i]:
            for j in range(D):
                U[i, j] = lower[j] + fresh[m, j] * (upper[j] - lower[j])
            m += 1
        else:
            _move(X, i, u[i, 1], u[i, 2], u[i, 3], U[i])
    cumulative = np.cumsum(fit)
    total = cumulative[-1]
    for o in range(Pf, Pf + Po):
        if total > 0.0:
            s = np.searchsorted(cumulative, u[o, 0] * total, side="right")
            if s >= Pf:
                s = Pf - 1
        else:
            # Every source infinitely bad: roulette is undefined, choose uniformly.
            s = int(u[o, 0] * Pf)
        source[o] = s
        _move(X, s, u[o, 1], u[o, 2], u[o, 3], U[o])
    return U


@njit(cache=True, nogil=True)
def _tell(state, U, fU, params, g, rng):
    X, fX, fit, trial, source, scout, L = state
    for t in range(U.shape[0]):
        s = source[t]
        if (t < X.shape[0] and scout[t]) or fU[t] <= fX[s]:
            X[s] = U[t]
            fX[s] = fU[t]
            fit[s] = _fitness(fU[t])
            trial[s] = 0
        else:
            trial[s] += 1


@njit(cache=True, nogil=True)
def _drive(X0, lower, upper, params, gmax, rng, kernel):
    return run_loop("kabc", X0, lower, upper, params, gmax, rng, kernel)


register(
    Optimizer(
        "kabc",
        KABCSettings,
        _init,
        _ask,
        _tell,
        _drive,
        "basic ABC with KABC's Pf/Po/limit split (KABC's own change not recovered)",
        initial_size=lambda s: s.food_sources,
    )
)
