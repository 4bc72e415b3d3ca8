"""The registry of population algorithms: each name and its :class:`~coopik.optimizers.base.Optimizer`.

Each algorithm's module registers itself on import; :mod:`coopik.optimizers` imports them in
the order :func:`names` lists (the paper's method first).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..registry import Registry

if TYPE_CHECKING:
    from .base import Optimizer

__all__ = ["register", "get", "names"]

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
