"""Flower pollination algorithm, FPA (Yang 2012; reconstruction.md section 6.2).

Each generation, for every flower i::

    global (biotic) pollination, if rand < p:   x_i' = x_i + L o (g* - x_i)
    local (abiotic) pollination, otherwise:     x_i' = x_i + eps (x_j - x_k)
    x_i <- x_i' if f'(x_i') <= f'(x_i)                                   (greedy)

- L = levy_scale * step per dimension, with Mantegna's Levy step of exponent lambda:
  ``step = u / |v|^(1/lambda)``, u ~ N(0, sigma_u^2), v ~ N(0, 1), and
  ``sigma_u = [Gamma(1+lambda) sin(pi lambda / 2) / (Gamma((1+lambda)/2) lambda 2^((lambda-1)/2))]^(1/lambda)``
  (0.696575 for lambda = 1.5); levy_scale = 0.01 as in Yang's reference code.
- eps ~ U[0, 1] is one scalar per flower; j != k are two random flowers (either may be i, as
  in Yang's code, which takes the first two entries of a random permutation).
- ``global_if="rand<p"`` follows the paper's pseudo-code (global with probability p = 0.8);
  ``"rand>p"`` follows Yang's reference code (global with probability 1 - p).

Batched form: Yang's loop updates g* (and the flower itself) right after every accepted move,
so later flowers of the same generation already see it. Here all N trial flowers of a
generation are built from the population as it stood at the start of the generation and
evaluated as one batch; the greedy replacements are then applied and g* is the best flower
after the batch. That is the vectorised form of "update g* after every accepted move": g*
is never stale by more than one generation, and one generation costs exactly N evaluations.
No clipping: the bounds act through the objective's penalty, as for the other algorithms.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from coopik.exceptions import SettingsError
from coopik.optimizers.base import OptimizerSettings
from coopik.optimizers.base import greedy_init as _init
from coopik.optimizers.base import greedy_tell as _tell
from coopik.optimizers.compiled_loop import run_loop
from coopik.optimizers.registry import Optimizer, register

__all__ = ["FPASettings", "GLOBAL_IF", "mantegna_sigma"]

GLOBAL_IF = ("rand<p", "rand>p")


def mantegna_sigma(lam: float) -> float:
    """Standard deviation sigma_u of the numerator of Mantegna's Levy step of exponent ``lam``."""
    num = math.gamma(1.0 + lam) * math.sin(math.pi * lam / 2.0)
    den = math.gamma((1.0 + lam) / 2.0) * lam * 2.0 ** ((lam - 1.0) / 2.0)
    return (num / den) ** (1.0 / lam)


@dataclass
class FPASettings(OptimizerSettings):
    """FPA settings (paper defaults: N = 30, Gmax = 1000, p = 0.8, lambda = 1.5)."""

    p: float = 0.8  # switch probability between global and local pollination, in [0, 1]
    lam: float = 1.5  # Levy exponent lambda, in (0, 2) (lambda = 2 makes sigma_u zero)
    levy_scale: float = 0.01  # factor from Mantegna's step to L, > 0 (Yang's code: 0.01)
    global_if: str = "rand<p"  # "rand<p": global with probability p (paper); "rand>p": with 1 - p (Yang's code)

    def validate(self) -> None:
        """Raise :class:`SettingsError` for a value out of range (names the field)."""
        super().validate()
        self._check_range("p", 0.0, 1.0)
        self._check_range("lam", 0.0, 2.0, open_low=True)
        if self.lam >= 2.0:
            raise SettingsError(f"'lam' must be in (0.0, 2.0), got {self.lam} (sigma_u vanishes at 2)")
        value = self.levy_scale
        if (
            isinstance(value, bool)
            or not isinstance(value, (int, float, np.integer, np.floating))
            or not math.isfinite(value)
            or value <= 0
        ):
            raise SettingsError(f"'levy_scale' must be a finite number > 0, got {value!r}")
        self._check_choice("global_if", GLOBAL_IF)

    def params(self) -> tuple:
        """``(p, lam, sigma_u, levy_scale, global_if index)`` for the numba functions."""
        return (
            float(self.p),
            float(self.lam),
            mantegna_sigma(float(self.lam)),
            float(self.levy_scale),
            GLOBAL_IF.index(self.global_if),
        )


@njit(cache=True, nogil=True)
def _ask(state, lower, upper, params, g, gmax, rng):
    X, fX, best = state
    p, lam, sigma_u, levy_scale, global_if = params
    N, D = X.shape
    # Bulk draws, the same count every generation whatever the branches: columns of u are
    # (branch, eps, j, k); z holds Mantegna's u (scaled below) in [0, D) and v in [D, 2D).
    u = rng.random((N, 4))
    z = rng.standard_normal((N, 2 * D))
    gs = X[best[0]]
    inv_lam = 1.0 / lam
    U = np.empty_like(X)
    for i in range(N):
        is_global = u[i, 0] < p if global_if == 0 else u[i, 0] > p
        if is_global:
            for j in range(D):
                step = sigma_u * z[i, j] / abs(z[i, D + j]) ** inv_lam
                U[i, j] = X[i, j] + levy_scale * step * (gs[j] - X[i, j])
        else:
            # Two distinct flowers without a rejection loop: k skips over j.
            a = int(u[i, 2] * N)
            b = int(u[i, 3] * (N - 1))
            if b >= a:
                b += 1
            eps = u[i, 1]
            for j in range(D):
                U[i, j] = X[i, j] + eps * (X[a, j] - X[b, j])
    return U


@njit(cache=True, nogil=True)
def _drive(X0, lower, upper, params, gmax, rng, kernel):
    return run_loop("fpa", X0, lower, upper, params, gmax, rng, kernel)


register(
    Optimizer(
        "fpa",
        FPASettings,
        _init,
        _ask,
        _tell,
        _drive,
        "flower pollination algorithm (Yang 2012), Mantegna Levy flights",
    )
)
