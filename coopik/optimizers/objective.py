"""The objectives the drivers run: compiled objectives registered by kernel type, and stopping objectives.

A problem (e.g. :mod:`coopik.problem.paper_objective`) registers its kernel's ``typing.NamedTuple`` class with
:func:`register_objective`; an objective whose ``kernel`` attribute is an instance of it then
runs on the compiled driver. :func:`objective_evaluate`, :func:`objective_finished` and
:func:`objective_aux_size` are the entry points compiled code calls: numba resolves them, at
compile time, to the functions registered for the kernel's class, so the compiled loop is
written once for every objective. Any other objective runs on the Python driver, which a
:class:`StoppingObjective` stops by its own test.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from numba.core.errors import TypingError
from numba.extending import overload

__all__ = [
    "CompiledObjective",
    "StoppingObjective",
    "register_objective",
    "compiled_objective",
    "objective_evaluate",
    "objective_finished",
    "objective_aux_size",
]


@dataclass(frozen=True)
class CompiledObjective:
    """One registered compiled objective: the kernel type it reads and its numba functions.

    All three functions are numba-compiled (``@njit``) and called from the compiled drivers.
    """

    kernel_type: type  # a typing.NamedTuple class: the data the functions read
    evaluate: (
        Callable  # evaluate(X (N, D), kernel, f_out (N,), aux_out (N, aux_size)): f(X) and per-individual aux values
    )
    finished: Callable  # finished(x_best (D,), f_best, aux_best (aux_size,), kernel) -> bool: the stop test
    aux_size: Callable  # aux_size(kernel) -> int: the number of auxiliary values per individual


_OBJECTIVES: dict[type | None, CompiledObjective] = {}


def register_objective(
    kernel_type: type, evaluate: Callable, finished: Callable, aux_size: Callable
) -> CompiledObjective:
    """Register the compiled objective that reads kernels of ``kernel_type``.

    Args:
        kernel_type: a ``typing.NamedTuple`` class; an objective whose ``kernel`` attribute is
            an instance of it runs on the compiled driver.
        evaluate: ``@njit evaluate(X, kernel, f_out, aux_out)``, filling f(X) (N,) and the
            auxiliary values (N, aux_size) (e.g. the position errors) of every individual.
        finished: ``@njit finished(x_best, f_best, aux_best, kernel) -> bool``, the stop test
            on the best point.
        aux_size: ``@njit aux_size(kernel) -> int``.

    The drivers compiled with these functions are cached on disk by numba, which checks only
    the drivers' own files; so the module that defines them must be listed in
    ``coopik._core.numba_cache._KERNEL_SOURCES`` (an edit there then starts a fresh cache).

    Returns:
        The registry entry.

    Raises:
        ValueError: ``kernel_type`` is not a NamedTuple class or is registered already.
    """
    # numba types a NamedTuple instance by its class, which the drivers look up below; a
    # plain tuple carries no class to look up.
    if not (isinstance(kernel_type, type) and issubclass(kernel_type, tuple) and hasattr(kernel_type, "_fields")):
        raise ValueError(f"kernel_type must be a typing.NamedTuple class, got {kernel_type!r}")
    if kernel_type in _OBJECTIVES:
        raise ValueError(f"an objective for kernel type {kernel_type.__qualname__} is registered already")
    entry = CompiledObjective(kernel_type, evaluate, finished, aux_size)
    _OBJECTIVES[kernel_type] = entry
    return entry


def compiled_objective(objective: object) -> CompiledObjective | None:
    """The registered compiled objective of ``objective.kernel``, or None (then the Python driver runs)."""
    return _OBJECTIVES.get(type(getattr(objective, "kernel", None)))


@runtime_checkable
class StoppingObjective(Protocol):
    """An objective with its own stop test, for the Python driver (e.g. a cooperative IK problem).

    ``evaluate`` returns ``(f (N,), aux (N, m))``; ``finished`` is the stop test on the best
    point with its f and aux row. A registered compiled objective should offer the same test
    here, so that both drivers agree (the Python driver runs when a callback is given).
    """

    def __call__(self, X: np.ndarray) -> np.ndarray:
        """f(X) (N,) for a population X (N, D)."""

    def evaluate(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(f (N,), aux (N, m))`` for a population X (N, D)."""

    def finished(self, x_best: np.ndarray, f_best: float, aux_best: np.ndarray) -> bool:
        """Whether the best point (D,), its f and its aux row (m,) meet the stop test."""


# ---- the entry points of compiled code ---------------------------------------------------


def _registered(kernel) -> CompiledObjective:
    # ``kernel`` is a numba type here; a NamedTuple type knows the Python class it came from.
    entry = _OBJECTIVES.get(getattr(kernel, "instance_class", None))
    if entry is None:
        raise TypingError(f"no compiled objective is registered for a kernel of type {kernel} (see register_objective)")
    return entry


def objective_evaluate(X, kernel, f_out, aux_out):
    """f(X) into ``f_out`` (N,) and aux values into ``aux_out`` (N, m) by the objective registered for ``kernel``.

    Callable from compiled code only.
    """
    raise TypeError("objective_evaluate is called from numba-compiled code only")


def objective_finished(x_best, f_best, aux_best, kernel):
    """The stop test of the objective registered for ``kernel``. Callable from compiled code only."""
    raise TypeError("objective_finished is called from numba-compiled code only")


def objective_aux_size(kernel):
    """Auxiliary values per individual of the objective registered for ``kernel``. Compiled code only."""
    raise TypeError("objective_aux_size is called from numba-compiled code only")


@overload(objective_evaluate, jit_options={"cache": True, "nogil": True})  # type: ignore[typeddict-unknown-key]  # numba's stub omits the cache option
def _objective_evaluate(X, kernel, f_out, aux_out):
    evaluate = _registered(kernel).evaluate

    def impl(X, kernel, f_out, aux_out):
        evaluate(X, kernel, f_out, aux_out)

    return impl


@overload(objective_finished, jit_options={"cache": True, "nogil": True})  # type: ignore[typeddict-unknown-key]  # numba's stub omits the cache option
def _objective_finished(x_best, f_best, aux_best, kernel):
    finished = _registered(kernel).finished

    def impl(x_best, f_best, aux_best, kernel):
        return finished(x_best, f_best, aux_best, kernel)

    return impl


@overload(objective_aux_size, jit_options={"cache": True, "nogil": True})  # type: ignore[typeddict-unknown-key]  # numba's stub omits the cache option
def _objective_aux_size(kernel):
    aux_size = _registered(kernel).aux_size

    def impl(kernel):
        return aux_size(kernel)

    return impl
