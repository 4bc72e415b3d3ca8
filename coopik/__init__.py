"""coopik: inverse kinematics of cooperative mobile manipulators.

A compiled, bounded, least-motion local solver with a global rescue (``hybrid``, the
default), and the paper's self-adaptive differential evolution (``sde``, Hernandez-Barragan
et al., PeerJ CS 2021) with its baselines, on Pinocchio models:

>>> import coopik
>>> robot = coopik.CooperativeRobot.youbots()
>>> sol = coopik.solve_ik(robot, [0.5, 0.0, 0.35], [[0.0, -0.5, 0.0]], robot.middle)
"""

from ._numba_cache import configure as _configure_numba_cache

_configure_numba_cache()

from . import exceptions, optimizers, paths, solvers  # noqa: E402  (after the cache is set up)
from .exceptions import CoopikError  # noqa: E402
from .batch import BatchResult, solve_many  # noqa: E402
from .ik import IKSolution, solve_ik  # noqa: E402
from .problem import CooperativeIKProblem, ProblemSettings  # noqa: E402
from .robot import CooperativeRobot  # noqa: E402
from .solvers import HybridSettings, LMSettings, algorithms  # noqa: E402
from .solvers import make_solver_settings as make_settings  # noqa: E402
from .tracking import TrackingResult, track_path  # noqa: E402

__version__ = "0.1.0"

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
    "LMSettings",
    "HybridSettings",
    "algorithms",
    "make_settings",
    "CoopikError",
    "exceptions",
    "optimizers",
    "paths",
    "solvers",
    "__version__",
]
