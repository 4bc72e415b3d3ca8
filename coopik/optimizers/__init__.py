"""Population-based optimizers behind one interface (see :mod:`coopik.optimizers.base`).

``coopik.optimizers.names()`` lists them; ``minimize(objective, bounds, algorithm=...)`` runs one.
"""

from . import sde  # noqa: F401  (registers sde and de; imported first so names() lists them first)
from . import cfpso, fpa, kabc  # noqa: F401  (register the paper's baselines)
from .base import (
    OptimizeResult,
    Optimizer,
    OptimizerSettings,
    as_generator,
    as_seed,
    check_settings,
    get,
    make_settings,
    minimize,
    names,
    register,
)
from .cfpso import CFPSOSettings
from .fpa import FPASettings
from .kabc import KABCSettings
from .sde import DESettings, SDESettings

__all__ = [
    "OptimizeResult",
    "Optimizer",
    "OptimizerSettings",
    "SDESettings",
    "DESettings",
    "CFPSOSettings",
    "FPASettings",
    "KABCSettings",
    "as_generator",
    "as_seed",
    "check_settings",
    "get",
    "make_settings",
    "minimize",
    "names",
    "register",
]
