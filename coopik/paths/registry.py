"""The registry of path types: each ``task.path`` type's schema and, for a curve, its function.

A path type is one module of :mod:`coopik.paths` that defines a :class:`PathSpec` subclass (the
keys of ``task.path`` for its ``type``, and how they become points) and registers it with
:func:`register`. :mod:`coopik.task` builds its union of path specs from :func:`spec_union`, so
a new path type needs that one module (imported by ``coopik/paths/__init__.py``) and its test.
"""

from __future__ import annotations

import typing
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, ClassVar

import numpy as np
from pydantic import Field

from coopik._core.registry import Registry
from coopik.exceptions import InputError
from coopik.paths.schema import Spec

__all__ = ["PathSpec", "PathType", "register", "path_type", "path_types", "spec_union", "names", "get", "paper_paths"]


class PathSpec(Spec):
    """The ``task.path`` section of one path type; a subclass declares ``type: Literal["<name>"]``."""

    # The key of task.path that an InputError of generate() is reported at (None: task.path).
    error_field: ClassVar[str | None] = None

    def generate(self, folder: Path) -> np.ndarray:
        """The path's (M, 3) points [m] in the world frame.

        Args:
            folder: the task file's folder, which relative file names resolve against.

        Raises:
            InputError: the points cannot be made (e.g. a missing file).
        """
        raise NotImplementedError(f"{type(self).__name__} does not define generate()")

    def point_count(self) -> int | None:
        """M, known before :meth:`generate` runs (for size checks); None if only the points tell."""
        return getattr(self, "points", None)


@dataclass(frozen=True)
class PathType:
    """One kind of ``task.path``: its name, its schema and, for a parametric curve, its function."""

    name: str  # the value of `type:` in a task file
    spec: type[PathSpec]  # the schema of task.path of this type
    curve: Callable[..., np.ndarray] | None = None  # f(points, **options) -> (M, 3) [m], for a curve
    paper: bool = False  # one of the paper's four paths (names(), get())


_TYPES: Registry[PathType] = Registry("path type", field="type")


def _entries() -> list[PathType]:
    return [_TYPES.get(name) for name in _TYPES.names()]


def register(spec: type[PathSpec], *, curve: Callable[..., np.ndarray] | None = None, paper: bool = False) -> PathType:
    """Add a path type, named by the ``Literal`` of its spec's ``type`` field.

    Args:
        spec: the schema of ``task.path`` for this type.
        curve: for a parametric curve, its function of the point count and the spec's other keys.
        paper: whether it is one of the paper's paths (listed by :func:`names`).

    Returns:
        The new entry.

    Raises:
        ValueError: the spec's ``type`` is not one literal, or that name is registered already.
    """
    tags = typing.get_args(spec.model_fields["type"].annotation) if "type" in spec.model_fields else ()
    if len(tags) != 1 or not isinstance(tags[0], str):
        raise ValueError(f"{spec.__name__}.type must be Literal['<name>'] of one path type name")
    return _TYPES.register(PathType(tags[0], spec, curve, paper))


def path_types() -> tuple[str, ...]:
    """Every registered path type's name, in registration order (the paper's four first)."""
    return tuple(_TYPES.names())


def path_type(name: str) -> PathType:
    """The registered path type called ``name``.

    Raises:
        InputError: an unknown name (the message lists the registered ones).
    """
    if name not in _TYPES:
        raise InputError(f"unknown path type {name!r}; expected one of: {', '.join(_TYPES.names())}", name="type")
    return _TYPES.get(name)


def spec_union() -> Any:
    """The union of every registered path spec, discriminated by ``type`` (for a pydantic field)."""
    specs = tuple(entry.spec for entry in _entries())
    return Annotated[typing.Union[specs], Field(discriminator="type")]  # noqa: UP007 (a runtime tuple)


def paper_paths() -> dict[str, Callable[..., np.ndarray]]:
    """The paper's paths by name, in the paper's order (1 sinusoidal … 4 rose), each its function."""
    return {entry.name: entry.curve for entry in _entries() if entry.paper and entry.curve is not None}


def names() -> list[str]:
    """The paper paths' names, in the paper's order (1 sinusoidal … 4 rose)."""
    return list(paper_paths())


def get(name: str) -> Callable[..., np.ndarray]:
    """The paper path function called ``name``.

    Raises:
        InputError: an unknown name (the message lists the valid ones).
    """
    paper = paper_paths()
    try:
        return paper[name]
    except (KeyError, TypeError):
        raise InputError(f"unknown path {name!r}; the paper paths are: {', '.join(paper)}", name="name") from None
