"""Exceptions raised by coopik.

Every error a user can cause derives from :class:`CoopikError`, so a caller (and the
command line) can catch one class and print its message: the messages name the file,
field, joint or frame at fault and list the valid choices.
"""

from __future__ import annotations

__all__ = [
    "CoopikError",
    "ModelError",
    "FrameNotFound",
    "JointNotFound",
    "BoundsError",
    "InputError",
    "TaskError",
    "SettingsError",
    "ResultsError",
]


class CoopikError(Exception):
    """Base class of every error coopik raises on bad input."""


class ModelError(CoopikError):
    """A robot description cannot be found, expanded (xacro) or parsed (URDF, Pinocchio)."""


class FrameNotFound(ModelError):
    """An end-effector frame name that the model does not have."""


class JointNotFound(ModelError):
    """A joint name that the model (or its decision variables) does not have."""


class BoundsError(ModelError):
    """A decision variable has no finite bounds, or the given bounds are malformed."""


class InputError(CoopikError, ValueError):
    """An array argument has the wrong shape, is not finite, or lies outside the bounds."""


class TaskError(CoopikError):
    """A YAML task file is missing, malformed or does not match the schema."""


class SettingsError(CoopikError, ValueError):
    """An optimizer or problem setting has an invalid value, or the algorithm is unknown."""


class ResultsError(CoopikError):
    """A results folder is missing or does not hold a saved run."""
