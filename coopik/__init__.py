"""coopik: inverse kinematics of cooperative mobile manipulators by self-adaptive differential evolution."""

from . import exceptions
from .exceptions import CoopikError
from .robot import CooperativeRobot

__version__ = "0.1.0"

__all__ = ["CooperativeRobot", "CoopikError", "exceptions", "__version__"]
