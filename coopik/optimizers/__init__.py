"""Population-based optimizers behind one interface (see :mod:`coopik.optimizers.base`).

``coopik.optimizers.names()`` lists them; ``minimize(objective, bounds, algorithm=...)`` runs one.
The package knows no particular objective: a compiled one registers its kernel type with
``register_objective`` (as :mod:`coopik.problem` does), anything else runs on the Python driver.
"""

from .._numba_cache import configure as _configure_numba_cache

_configure_numba_cache()  # before any kernel of the package is defined

from . import sde  # noqa: F401  (registers sde and de first, so names() lists the paper's method first)

# isort: split
from . import cfpso, fpa, kabc  # noqa: F401  (register the paper's baselines)
from .base import (
    CompiledObjective,
    Optimizer,
    OptimizeResult,
    OptimizerSettings,
    StoppingObjective,
    as_generator,
    as_seed,
    check_settings,
    compiled_objective,
    get,
    make_settings,
    minimize,
    names,
    register,
    register_objective,
)
from .cfpso import CFPSOSettings
from .fpa import FPASettings
from .kabc import KABCSettings
from .sde import DESettings, SDESettings

__all__ = [
    "CompiledObjective",
    "StoppingObjective",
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
    "compiled_objective",
    "get",
    "make_settings",
    "minimize",
    "names",
    "register",
    "register_objective",
]
