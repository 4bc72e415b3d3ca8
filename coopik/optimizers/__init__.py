"""Population-based optimizers behind one interface (see :mod:`coopik.optimizers.base`).

``coopik.optimizers.names()`` lists them; ``minimize(objective, bounds, algorithm=...)`` runs one.
The package knows no particular objective: a compiled one registers its kernel type with
``register_objective`` (as :mod:`coopik.problem` does), anything else runs on the Python driver.

The modules: :mod:`~coopik.optimizers.base` (the ask/tell contract and settings),
:mod:`~coopik.optimizers.registry` (the algorithms by name),
:mod:`~coopik.optimizers.objective` (compiled and stopping objectives),
:mod:`~coopik.optimizers.compiled_loop` (the generation loop in machine code),
:mod:`~coopik.optimizers.driver` (:func:`minimize` and the Python loop), and one module per
algorithm.
"""

from .. import _numba_cache  # noqa: F401  (first: importing it sets numba's cache folder, before any kernel)

# isort: split
from . import sde  # noqa: F401  (registers sde and de first, so names() lists the paper's method first)

# isort: split
from . import cfpso, fpa, kabc  # noqa: F401  (register the paper's baselines)
from .base import (
    Optimizer,
    OptimizeResult,
    OptimizerSettings,
    as_generator,
    as_seed,
    check_settings,
    make_settings,
)
from .cfpso import CFPSOSettings
from .driver import minimize
from .fpa import FPASettings
from .kabc import KABCSettings
from .objective import CompiledObjective, StoppingObjective, compiled_objective, register_objective
from .registry import get, names, register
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
