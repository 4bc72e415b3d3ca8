"""coopik: inverse kinematics of cooperative mobile manipulators.

A compiled, bounded, least-motion local solver with a global rescue (``hybrid``, the
default), and the paper's self-adaptive differential evolution (``sde``, Hernandez-Barragan
et al., PeerJ CS 2021) with its baselines, on Pinocchio models:

>>> import coopik
>>> robot = coopik.CooperativeRobot.youbots()
>>> sol = coopik.solve_ik(robot, [0.5, 0.0, 0.35], [[0.0, -0.5, 0.0]], robot.middle)
"""

from importlib import import_module
from typing import TYPE_CHECKING

from coopik._core.version import __version__

# Names load on first use (PEP 562), so `coopik --help` or `import coopik.paths` does not pay
# for numba and Pinocchio; the kernel packages set numba's cache folder before any kernel.
_LAZY = {
    "CooperativeRobot": "model.robot",
    "CooperativeIKProblem": "problem",
    "ProblemSettings": "problem",
    "IKSolution": "solvers",
    "solve_ik": "run.ik",
    "solve_many": "run.batch",
    "BatchResult": "run.batch",
    "TrackingResult": "run.result",
    "track_path": "run.tracking",
    "track_object": "run.tracking",
    "retime": "motion.timing",
    "TimedMotion": "motion.trajectory",
    "Orientation": "goals",
    "CollisionSettings": "goals",
    "Obstacle": "model.collision.obstacles",
    "LMSettings": "solvers",
    "HybridSettings": "solvers",
    "algorithms": "solvers",
    "make_settings": "solvers",
    "CoopikError": "exceptions",
    "Problem": "run.problem",
    "bind": "run.problem",
}
_SUBMODULES = (
    "exceptions",
    "paper",
    "model",
    "goals",
    "problem",
    "optimizers",
    "solvers",
    "run",
    "paths",
    "poses",
    "task",
    "report",
    "viz",
    "study",
    "cli",
)

if TYPE_CHECKING:  # for type checkers and IDEs: the same names, imported eagerly
    from coopik import exceptions, optimizers, paths, poses, solvers
    from coopik.exceptions import CoopikError
    from coopik.goals import CollisionSettings, Orientation
    from coopik.model.collision.obstacles import Obstacle
    from coopik.model.robot import CooperativeRobot
    from coopik.motion.timing import retime
    from coopik.motion.trajectory import TimedMotion
    from coopik.problem.paper_objective import CooperativeIKProblem, ProblemSettings
    from coopik.run.batch import BatchResult, solve_many
    from coopik.run.ik import solve_ik
    from coopik.run.problem import Problem, bind
    from coopik.run.result import TrackingResult
    from coopik.run.tracking import track_object, track_path
    from coopik.solvers import HybridSettings, IKSolution, LMSettings, algorithms
    from coopik.solvers import make_solver_settings as make_settings


def __getattr__(name: str):
    if name in _LAZY:
        module = import_module(f".{_LAZY[name]}", __name__)
        value = getattr(module, "make_solver_settings" if name == "make_settings" else name)
    elif name in _SUBMODULES:
        value = import_module(f".{name}", __name__)
    else:
        raise AttributeError(f"module 'coopik' has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY) | set(_SUBMODULES))


__all__ = [
    "CooperativeRobot",
    "CooperativeIKProblem",
    "ProblemSettings",
    "IKSolution",
    "solve_ik",
    "solve_many",
    "BatchResult",
    "TrackingResult",
    "track_path",
    "track_object",
    "retime",
    "TimedMotion",
    "Orientation",
    "CollisionSettings",
    "Obstacle",
    "LMSettings",
    "HybridSettings",
    "algorithms",
    "make_settings",
    "CoopikError",
    "Problem",
    "bind",
    "exceptions",
    "optimizers",
    "paths",
    "poses",
    "solvers",
    "__version__",
]
