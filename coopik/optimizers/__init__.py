"""Population-based optimizers behind one interface (see :mod:`coopik.optimizers.base`).

``coopik.optimizers.names()`` lists them; ``minimize(objective, bounds, algorithm=...)`` runs one.
"""

from . import sde  # noqa: F401  (registers sde and de)
from .base import (
    OptimizeResult,
    Optimizer,
    OptimizerSettings,
    as_generator,
    get,
    make_settings,
    minimize,
    names,
    register,
)
from .sde import DESettings, SDESettings

__all__ = [
    "OptimizeResult",
    "Optimizer",
    "OptimizerSettings",
    "SDESettings",
    "DESettings",
    "as_generator",
    "get",
    "make_settings",
    "minimize",
    "names",
    "register",
]
