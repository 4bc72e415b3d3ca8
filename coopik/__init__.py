"""coopik: inverse kinematics of cooperative mobile manipulators by self-adaptive differential evolution.

The paper's method (Hernandez-Barragan et al., PeerJ CS 2021) on Pinocchio models, compiled:

>>> import coopik
>>> robot = coopik.CooperativeRobot.youbots()
>>> sol = coopik.solve_ik(robot, [0.5, 0.0, 0.35], [[0.0, -0.5, 0.0]], robot.middle)
"""

from ._numba_cache import configure as _configure_numba_cache

_configure_numba_cache()

from . import exceptions, optimizers, paths  # noqa: E402  (after the cache is set up)
from .exceptions import CoopikError  # noqa: E402
from .ik import IKSolution, solve_ik
from .problem import CooperativeIKProblem, ProblemSettings
from .robot import CooperativeRobot
from .tracking import TrackingResult, track_path

__version__ = "0.1.0"

__all__ = [
    "CooperativeRobot",
    "CooperativeIKProblem",
    "ProblemSettings",
    "IKSolution",
    "solve_ik",
    "TrackingResult",
    "track_path",
    "CoopikError",
    "exceptions",
    "optimizers",
    "paths",
    "__version__",
]
