"""Self-adaptive differential evolution with the SAMDECO mutation (paper eqs. 19-23).

Each generation, for every individual i (r1..r4 distinct and != i, reconstruction.md section 4)::

    v_i = x_r1 + F (x_r2 - x_r3)                              if rand >= G / Gmax  (DE/rand/1)
    v_i = x_best + F (x_r1 - x_r2) + F (x_r3 - x_r4)          otherwise            (DE/best/2)
    u_ji = v_ji if r_j <= CR or j = j_rand else x_ji          (binomial crossover, eq. 20)
    x_i <- u_i if f'(u_i) <= f'(x_i)                           (greedy selection, eq. 21)

so the search explores early and exploits late. ``switch="inverted"`` uses best/2 while
rand >= G / Gmax instead (the direction the paper's text leaves open); ``mutation="rand1"``
gives classic DE/rand/1/bin (registered as ``de``). The population is drawn anew for every
call (eq. 23, Algorithm 1); no clipping: the bounds act through the objective's penalty.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numba import njit

from coopik.optimizers.base import OptimizerSettings
from coopik.optimizers.base import greedy_init as _init
from coopik.optimizers.base import greedy_tell as _tell
from coopik.optimizers.compiled_loop import run_loop
from coopik.optimizers.registry import Optimizer, register

__all__ = ["SDESettings", "DESettings", "MUTATIONS", "SWITCHES"]

MUTATIONS = ("samdeco", "rand1", "best2")
SWITCHES = ("explore_first", "inverted")


@dataclass
class SDESettings(OptimizerSettings):
    """SDE settings (paper defaults: N = 30, Gmax = 1000, F = 0.5, CR = 0.8)."""

    F: float = 0.5  # differential weight, in [0, 2]
    CR: float = 0.8  # crossover probability, in [0, 1]
    mutation: str = "samdeco"  # "samdeco" (rand/1 <-> best/2 switch), "rand1" or "best2"
    switch: str = "explore_first"  # samdeco: rand/1 while rand >= G/Gmax ("explore_first") or best/2 then ("inverted")

    min_population: ClassVar[int] = 5  # best/2 needs four others besides i

    def validate(self) -> None:
        """Raise :class:`SettingsError` for a value out of range (names the field)."""
        super().validate()
        self._check_range("F", 0.0, 2.0)
        self._check_range("CR", 0.0, 1.0)
        self._check_choice("mutation", MUTATIONS)
        self._check_choice("switch", SWITCHES)

    def params(self) -> tuple:
        """``(F, CR, mutation index, switch index)`` for the numba functions."""
        return (float(self.F), float(self.CR), MUTATIONS.index(self.mutation), SWITCHES.index(self.switch))


@dataclass
class DESettings(SDESettings):
    """Classic DE/rand/1/bin: SDE's operators with the mutation fixed to rand/1."""

    mutation: str = "rand1"
    min_population: ClassVar[int] = 4


@njit(cache=True, nogil=True)
def _pick_others(u, n, i, scratch, out, m):
    # m distinct indices of [0, n) other than i: a partial Fisher-Yates shuffle driven by the
    # uniforms u (m,), so no rejection loop and a fixed number of draws per individual.
    k = 0
    for r in range(n):
        if r != i:
            scratch[k] = r
            k += 1
    for a in range(m):
        b = a + int(u[a] * (n - 1 - a))
        scratch[a], scratch[b] = scratch[b], scratch[a]
        out[a] = scratch[a]


@njit(cache=True, nogil=True)
def _ask(state, lower, upper, params, g, gmax, rng):
    pop, fit, best = state
    F, CR, mutation, switch = params
    N, D = pop.shape
    U = np.empty_like(pop)
    # One bulk draw per generation (per-call draws cost several times more under numba):
    # columns [0, D) crossover, D switch, D+1..D+4 partners, D+5 j_rand.
    u = rng.random((N, D + 6))
    r = np.empty(4, dtype=np.int64)
    scratch = np.empty(N - 1, dtype=np.int64)
    xb = pop[best[0]]
    for i in range(N):
        if mutation == 0:
            greedy = u[i, D] < g / gmax
            if switch == 1:
                greedy = not greedy
        else:
            greedy = mutation == 2
        _pick_others(u[i, D + 1 : D + 5], N, i, scratch, r, 4 if greedy else 3)
        j_rand = int(u[i, D + 5] * D)
        for j in range(D):
            if u[i, j] <= CR or j == j_rand:
                if greedy:
                    U[i, j] = xb[j] + F * (pop[r[0], j] - pop[r[1], j]) + F * (pop[r[2], j] - pop[r[3], j])
                else:
                    U[i, j] = pop[r[0], j] + F * (pop[r[1], j] - pop[r[2], j])
            else:
                U[i, j] = pop[i, j]
    return U


@njit(cache=True, nogil=True)
def _drive(X0, lower, upper, params, gmax, rng, kernel):
    return run_loop("sde", X0, lower, upper, params, gmax, rng, kernel)


register(
    Optimizer("sde", SDESettings, _init, _ask, _tell, _drive, "self-adaptive DE, SAMDECO mutation (the paper's method)")
)
register(Optimizer("de", DESettings, _init, _ask, _tell, _drive, "classic DE/rand/1/bin"))
