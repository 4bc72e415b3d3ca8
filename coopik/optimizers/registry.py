"""The registry of population algorithms: each name and its :class:`Optimizer`.

Each algorithm's module registers itself on import; :mod:`coopik.optimizers` imports them in
the order :func:`names` lists (the paper's method first).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from coopik._core.registry import Registry

__all__ = ["Optimizer", "register", "get", "names"]


@dataclass(frozen=True)
class Optimizer:
    """One registered algorithm: its settings class and its three numba functions."""

    name: str  # the registry's key, e.g. "sde"
    settings_class: type  # the algorithm's settings dataclass (an OptimizerSettings subclass)
    init: Callable  # @njit init(X0, f0, params, rng) -> state
    ask: Callable  # @njit ask(state, lower, upper, params, g, gmax, rng) -> U (N, D)
    tell: Callable  # @njit tell(state, U, fU, params, g, rng)
    drive: Callable  # the compiled loop with a registered objective kernel: ``return run_loop("<name>", ...)``
    summary: str  # one line for listings
    initial_size: Callable[[Any], int] = lambda s: s.population  # individuals of the initial population


_OPTIMIZERS: Registry[Optimizer] = Registry("optimizer", field="algorithm")


def register(optimizer: Optimizer) -> Optimizer:
    """Add an algorithm to the registry (its name must be new; raises ValueError otherwise)."""
    return _OPTIMIZERS.register(optimizer)


def get(name: str) -> Optimizer:
    """The registered algorithm ``name`` (raises :class:`SettingsError` listing the valid names)."""
    return _OPTIMIZERS.get(name)


def names() -> list[str]:
    """Registered algorithm names, e.g. ``["sde", "de", "cfpso", "fpa", "kabc"]``."""
    return _OPTIMIZERS.names()
