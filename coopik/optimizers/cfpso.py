"""Constriction-factor particle swarm optimisation, CFPSO (reconstruction.md section 6.1).

Clerc and Kennedy's constricted PSO with a global-best topology, as Collins & Shen (2017) use
it and the paper's baseline names it. Each generation, for every particle i::

    v_i <- chi [ v_i + C1 r1 o (pbest_i - x_i) + C2 r2 o (gbest - x_i) ]
    v_ij <- clip(v_ij, -vmax_j, vmax_j),  vmax_j = vmax_fraction (u_j - l_j)   (optional)
    x_i <- x_i + v_i

with r1, r2 ~ U[0, 1]^D drawn per particle and generation, and::

    chi = 2 / | 2 - phi - sqrt(phi^2 - 4 phi) |,   phi = C1 + C2 > 4

(0.729844 for the paper's C1 = C2 = 2.05). Velocities start at zero; pbest and gbest are
judged by the objective f'. Positions are not clipped: as for every algorithm here, the
bounds act only through the objective's penalty (eqs. 16-18), so all four are treated alike.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from coopik.exceptions import SettingsError
from coopik.optimizers.base import OptimizerSettings
from coopik.optimizers.compiled_loop import run_loop
from coopik.optimizers.registry import Optimizer, register

__all__ = ["CFPSOSettings", "constriction"]


def constriction(phi: float) -> float:
    """Clerc-Kennedy constriction coefficient chi for ``phi = C1 + C2 > 4``.

    Raises:
        SettingsError: ``phi <= 4``, where the square root of ``phi^2 - 4 phi`` is not real
            (or zero, where chi = 1 gives no constriction).
    """
    if not phi > 4.0:
        raise SettingsError(f"'C1' + 'C2' must exceed 4 for the constriction factor, got phi = {phi}")
    return 2.0 / abs(2.0 - phi - math.sqrt(phi * phi - 4.0 * phi))


@dataclass
class CFPSOSettings(OptimizerSettings):
    """CFPSO settings (paper defaults: N = 30, Gmax = 1000, C1 = C2 = 2.05)."""

    C1: float = 2.05  # cognitive acceleration (towards pbest), > 0; C1 + C2 must exceed 4
    C2: float = 2.05  # social acceleration (towards gbest), > 0; C1 + C2 must exceed 4
    vmax_fraction: float | None = 1.0  # velocity clamp as a fraction of each range u_j - l_j, > 0; None: no clamp

    def validate(self) -> None:
        """Raise :class:`SettingsError` for a value out of range (C1, C2 > 0 and C1 + C2 > 4)."""
        super().validate()
        for name in ("C1", "C2"):
            self._check_positive(name)
        constriction(float(self.C1) + float(self.C2))
        if self.vmax_fraction is not None:
            self._check_positive("vmax_fraction", "or None for no clamp")

    def _check_positive(self, name: str, alternative: str = "") -> None:
        value = getattr(self, name)
        ok = not isinstance(value, bool) and isinstance(value, (int, float, np.integer, np.floating))
        if not (ok and math.isfinite(value) and value > 0):
            extra = f" {alternative}" if alternative else ""
            raise SettingsError(f"'{name}' must be a finite number > 0{extra}, got {value!r}")

    @property
    def chi(self) -> float:
        """The constriction coefficient of these C1, C2."""
        return constriction(float(self.C1) + float(self.C2))

    def params(self) -> tuple:
        """``(C1, C2, chi, vmax_fraction)`` for the numba functions."""
        # An infinite fraction disables the clamp without a second code path in the kernel.
        vmax = math.inf if self.vmax_fraction is None else float(self.vmax_fraction)
        return (float(self.C1), float(self.C2), self.chi, vmax)


@njit(cache=True, nogil=True)
def _init(X0, f0, params, rng):
    X = X0.copy()
    V = np.zeros_like(X)
    best = np.zeros(1, dtype=np.int64)
    best[0] = np.argmin(f0)
    return X, V, X0.copy(), f0.copy(), best


@njit(cache=True, nogil=True)
def _ask(state, lower, upper, params, g, gmax, rng):
    X, V, P, fP, best = state
    C1, C2, chi, vmax_fraction = params
    N, D = X.shape
    # One bulk draw per generation: columns [0, D) are r1, [D, 2D) are r2.
    r = rng.random((N, 2 * D))
    gb = P[best[0]]
    U = np.empty_like(X)
    for i in range(N):
        for j in range(D):
            v = chi * (V[i, j] + C1 * r[i, j] * (P[i, j] - X[i, j]) + C2 * r[i, D + j] * (gb[j] - X[i, j]))
            vmax = vmax_fraction * (upper[j] - lower[j])
            if v > vmax:
                v = vmax
            elif v < -vmax:
                v = -vmax
            V[i, j] = v
            U[i, j] = X[i, j] + v
    return U


@njit(cache=True, nogil=True)
def _tell(state, U, fU, params, g, rng):
    X, V, P, fP, best = state
    # Particles move whatever their value; only the memories are greedy.
    X[:] = U
    for i in range(X.shape[0]):
        if fU[i] <= fP[i]:
            P[i] = U[i]
            fP[i] = fU[i]
    best[0] = np.argmin(fP)


@njit(cache=True, nogil=True)
def _drive(X0, lower, upper, params, gmax, rng, kernel):
    return run_loop("cfpso", X0, lower, upper, params, gmax, rng, kernel)


register(
    Optimizer(
        "cfpso", CFPSOSettings, _init, _ask, _tell, _drive, "constriction-factor PSO (Clerc-Kennedy), global best"
    )
)
