"""The Solver layer: every IK algorithm behind one interface (see :mod:`coopik.solvers.base`).

``coopik.algorithms()`` lists them: ``hybrid`` (the default: local first, global where it
fails), ``lm`` (the compiled local solver), then the population algorithms of
:mod:`coopik.optimizers` (``sde``, the paper's method, and its baselines).
"""

from coopik.optimizers import names as _population_names
from coopik.solvers.base import (
    PHASES,
    IKSolution,
    SolvedPoints,
    Solver,
    algorithms,
    get_solver,
    make_solver_settings,
    register_solver,
)
from coopik.solvers.hybrid import HybridSettings, HybridSolver
from coopik.solvers.lm import LOCAL_TOLERANCE, LMSettings, LocalSolver
from coopik.solvers.population import PopulationSolver

register_solver(HybridSolver())
register_solver(LocalSolver())
for _name in _population_names():
    register_solver(PopulationSolver(_name))

DEFAULT_ALGORITHM = "hybrid"

__all__ = [
    "PHASES",
    "DEFAULT_ALGORITHM",
    "IKSolution",
    "SolvedPoints",
    "Solver",
    "LMSettings",
    "HybridSettings",
    "LocalSolver",
    "HybridSolver",
    "PopulationSolver",
    "LOCAL_TOLERANCE",
    "algorithms",
    "get_solver",
    "make_solver_settings",
    "register_solver",
]
