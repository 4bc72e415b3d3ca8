"""Population-based optimizers behind one interface (see :mod:`coopik.optimizers.base`).

``coopik.optimizers.names()`` lists them; ``minimize(objective, bounds, algorithm=...)`` runs one.
The package knows no particular objective: a compiled one registers its kernel type with
``register_objective`` (as :mod:`coopik.problem.paper_objective` does), anything else runs on the Python driver.

The modules: :mod:`~coopik.optimizers.base` (the ask/tell contract and settings),
:mod:`~coopik.optimizers.registry` (the algorithms by name),
:mod:`~coopik.optimizers.objective` (compiled and stopping objectives),
:mod:`~coopik.optimizers.compiled_loop` (the generation loop in machine code),
:mod:`~coopik.optimizers.driver` (:func:`minimize` and the Python loop), and one module per
algorithm.
"""

from coopik._core import numba_cache as _numba_cache  # noqa: F401  (first: importing it sets numba's cache folder, before any kernel)

# isort: split
from coopik.optimizers import sde  # noqa: F401  (registers sde and de first, so names() lists the paper's method first)

# isort: split
from coopik._core.seeds import as_generator, as_seed
from coopik.optimizers import cfpso, fpa, kabc  # noqa: F401  (register the paper's baselines)
from coopik.optimizers.base import OptimizeResult, OptimizerSettings, check_settings, make_settings
from coopik.optimizers.cfpso import CFPSOSettings
from coopik.optimizers.driver import minimize
from coopik.optimizers.fpa import FPASettings
from coopik.optimizers.kabc import KABCSettings
from coopik.optimizers.objective import CompiledObjective, StoppingObjective, compiled_objective, register_objective
from coopik.optimizers.registry import Optimizer, get, names, register
from coopik.optimizers.sde import DESettings, SDESettings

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
