"""The exception hierarchy of coopik, rooted at :class:`CoopikError`.

Every error a user can cause derives from :class:`CoopikError`, so a caller (and the
command line) can catch one class and print its message. The messages name the file,
field, joint or frame at fault and list the valid choices; the same facts are kept on the
exception as attributes, so that a caller never has to parse a message.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any, NamedTuple

__all__ = [
    "CoopikError",
    "ModelError",
    "FrameNotFound",
    "JointNotFound",
    "UnsupportedJoint",
    "BoundsError",
    "InputError",
    "TaskError",
    "TaskProblem",
    "SettingsError",
    "ResultsError",
    "ResultsWarning",
    "VizError",
    "MissingExtraError",
]


class CoopikError(Exception):
    """Base class of every error coopik raises on bad input."""

    def __reduce__(self) -> tuple[Any, ...]:
        # the data attributes survive pickling (a Dask worker's error reaches the client whole)
        return (self.__class__, self.args, self.__dict__)


class ModelError(CoopikError):
    """A robot description cannot be found, expanded (xacro) or parsed (URDF, Pinocchio)."""


class FrameNotFound(ModelError):
    """An end-effector frame name that the model does not have.

    Attributes:
        name: the frame asked for (``None`` when none was given).
        frames: the frame names the model has, for the message's list of choices.
    """

    def __init__(self, message: str, name: str | None = None, frames: Sequence[str] = ()) -> None:
        super().__init__(message)
        self.name = name
        self.frames = tuple(frames)


class JointNotFound(ModelError):
    """A joint name that the model (or its decision variables) does not have.

    Attributes:
        name: the joint asked for.
        joints: the joint (or variable) names the model has.
    """

    def __init__(self, message: str, name: str | None = None, joints: Sequence[str] = ()) -> None:
        super().__init__(message)
        self.name = name
        self.joints = tuple(joints)


class UnsupportedJoint(ModelError):
    """The model has a joint type the compiled kernel does not cover.

    The robot then falls back to the Pinocchio backend; the error reaches a user only when
    the compiled backend was asked for explicitly.

    Attributes:
        joint: the joint's name.
        kind: Pinocchio's short name of its type (e.g. ``"SphericalZYX"``).
    """

    def __init__(self, message: str, joint: str | None = None, kind: str | None = None) -> None:
        super().__init__(message)
        self.joint = joint
        self.kind = kind


class BoundsError(ModelError):
    """A decision variable has no finite bounds, or the given bounds are malformed."""


class InputError(CoopikError, ValueError):
    """An array argument has the wrong shape, is not finite, or lies outside the bounds.

    Attributes:
        name: the argument at fault (e.g. ``"x_prev"``), when known.
    """

    def __init__(self, message: str, name: str | None = None) -> None:
        super().__init__(message)
        self.name = name


class TaskProblem(NamedTuple):
    """One thing wrong in a task or study file."""

    field: str  # dotted location, e.g. "task.path.points"
    line: int | None  # 1-based line in the file, when known
    message: str  # what was expected


class TaskError(CoopikError):
    """A YAML task file is missing, malformed or does not match the schema.

    Attributes:
        file: the file at fault, when there is one.
        problems: each field at fault with its line and what was expected (may be empty
            when the file as a whole is at fault, e.g. missing or not YAML).
    """

    def __init__(self, message: str, file: str | Path | None = None, problems: Sequence[TaskProblem] = ()) -> None:
        super().__init__(message)
        self.file = None if file is None else str(file)
        self.problems = tuple(problems)


class SettingsError(CoopikError, ValueError):
    """An optimizer or problem setting has an invalid value, or the algorithm is unknown.

    Attributes:
        field: the setting at fault (e.g. ``"population"`` or ``"algorithm"``), when known.
        choices: the valid values, when they are a finite set.
    """

    def __init__(self, message: str, field: str | None = None, choices: Sequence[str] = ()) -> None:
        super().__init__(message)
        self.field = field
        self.choices = tuple(choices)


class ResultsError(CoopikError):
    """A results folder is missing, does not hold a saved run, or would be overwritten.

    Attributes:
        folder: the results folder at fault, when known.
    """

    def __init__(self, message: str, folder: str | Path | None = None) -> None:
        super().__init__(message)
        self.folder = None if folder is None else str(folder)


class ResultsWarning(UserWarning):
    """A results folder was read in part: some saved points were torn or inconsistent and dropped."""


class VizError(CoopikError):
    """The meshcat server cannot be started or reached, or a view cannot be built."""


class MissingExtraError(CoopikError, ImportError):
    """A feature needs a package of an optional extra that is not installed.

    Attributes:
        package: the missing top-level package (``"matplotlib"``).
        extra: the extra of coopik that installs it (``"report"``: ``pip install "coopik[report]"``).
    """

    def __init__(self, message: str, package: str, extra: str) -> None:
        super().__init__(message)
        self.package = package
        self.extra = extra
