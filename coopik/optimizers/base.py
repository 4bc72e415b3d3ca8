"""The ask/tell contract every population algorithm implements: its settings, its entry and the run's result.

An algorithm is three numba functions over a state tuple of arrays:

- ``init(X0, f0, params, rng) -> state``: the state from an evaluated initial population;
- ``ask(state, lower, upper, params, g, gmax, rng) -> U``: the next batch of trial points;
- ``tell(state, U, fU, params, g, rng)``: take the batch's objective values in.

Those functions are the algorithm's only implementation; an :class:`Optimizer` bundles them
with the algorithm's :class:`OptimizerSettings` subclass and a one-line compiled ``drive``
(see :mod:`coopik.optimizers.compiled_loop`), and :func:`~coopik.optimizers.registry.register`
makes the algorithm known by name. :func:`greedy_init` and :func:`greedy_tell` are the
ready-made state and selection of algorithms with one-to-one greedy replacement.

This module also builds and checks settings (:func:`make_settings`, :func:`settings_from`,
:func:`check_settings`, :func:`check_memory`). The registry is :mod:`~coopik.optimizers.registry`,
the compiled objectives :mod:`~coopik.optimizers.objective`, the compiled generation loop
:mod:`~coopik.optimizers.compiled_loop` and :func:`~coopik.optimizers.driver.minimize` the driver.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields
from typing import Any, ClassVar

import numpy as np
from numba import njit

from coopik._core import memory
from coopik.exceptions import SettingsError
from coopik.optimizers.registry import Optimizer, get

__all__ = [
    "OptimizerSettings",
    "OptimizeResult",
    "Optimizer",
    "make_settings",
    "settings_from",
    "check_settings",
    "check_memory",
    "greedy_init",
    "greedy_tell",
    "MAX_POPULATION",
    "MAX_GENERATIONS",
]

# Caps on the sizes a run allocates up front, so that a typo (population: 1000000000) is a
# SettingsError naming the field, not a MemoryError: the population is N x D numbers per
# array, the compiled driver's history Gmax + 1 numbers. minimize() also checks the estimate
# against the memory available (coopik._core.memory.available_memory).
MAX_POPULATION = 1_000_000  # N; the paper's is 30
MAX_GENERATIONS = 10_000_000  # Gmax; the paper's is 1000 (the history alone is then 80 MB)
_ARRAYS_PER_INDIVIDUAL = 6  # (N, D) arrays a run holds at once: population, trials, the algorithm's state, a temporary


@dataclass
class OptimizerSettings:
    """Settings every algorithm has; each algorithm's dataclass adds its own."""

    population: int = 30  # N, individuals evaluated per generation
    max_generations: int = 1000  # Gmax, the generation budget

    min_population: ClassVar[int] = 2  # the fewest individuals the algorithm's operators work with

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise :class:`SettingsError` for a value out of range (names the field)."""
        if isinstance(self.population, bool) or not isinstance(self.population, (int, np.integer)):
            raise SettingsError(f"'population' must be an integer, got {self.population!r}", field="population")
        if self.population < self.min_population:
            raise SettingsError(
                f"'population' must be at least {self.min_population} for {type(self).__name__}, got {self.population}",
                field="population",
            )
        if self.population > MAX_POPULATION:
            raise SettingsError(
                f"'population' must be at most {MAX_POPULATION} "
                f"(coopik.optimizers.base.MAX_POPULATION), got {self.population}",
                field="population",
            )
        if isinstance(self.max_generations, bool) or not isinstance(self.max_generations, (int, np.integer)):
            raise SettingsError(
                f"'max_generations' must be an integer, got {self.max_generations!r}", field="max_generations"
            )
        if self.max_generations < 1:
            raise SettingsError(f"'max_generations' must be >= 1, got {self.max_generations}", field="max_generations")
        if self.max_generations > MAX_GENERATIONS:
            raise SettingsError(
                f"'max_generations' must be at most {MAX_GENERATIONS} "
                f"(coopik.optimizers.base.MAX_GENERATIONS), got {self.max_generations}",
                field="max_generations",
            )

    def _check_range(self, name: str, lo: float, hi: float, *, open_low: bool = False) -> None:
        value = getattr(self, name)
        if (
            isinstance(value, bool)
            or not isinstance(value, (int, float, np.floating, np.integer))
            or not np.isfinite(value)
        ):
            raise SettingsError(f"'{name}' must be a number in [{lo}, {hi}], got {value!r}", field=name)
        if (value <= lo if open_low else value < lo) or value > hi:
            bracket = "(" if open_low else "["
            raise SettingsError(f"'{name}' must be in {bracket}{lo}, {hi}], got {value}", field=name)

    def _check_choice(self, name: str, choices: tuple[str, ...]) -> None:
        value = getattr(self, name)
        if value not in choices:
            raise SettingsError(
                f"'{name}' must be one of {', '.join(choices)}, got {value!r}", field=name, choices=choices
            )

    def params(self) -> tuple:
        """The algorithm's parameters as a flat tuple for its numba functions."""
        return ()

    def to_dict(self) -> dict:
        """The settings as a plain dict (for summaries)."""
        return asdict(self)


@dataclass
class OptimizeResult:
    """What a run of an optimizer found."""

    x: np.ndarray  # (D,) best point [m or rad]
    fun: float  # objective at x
    generations: int  # generations run (0: the initial population already met the stop test)
    evaluations: int  # objective evaluations, counting the initial population
    found: bool  # the stop test held at x (for the cooperative problem: every e_k below tolerance)
    history: np.ndarray = field(repr=False)  # (generations + 1,) best objective after each generation
    errors: np.ndarray | None = (
        None  # (aux_size,) the objective's auxiliary values at x (cooperative problem: e_k [m]); None for plain callables
    )
    time: float = 0.0  # wall time of the run [s]
    message: str = ""


def check_memory(opt: Optimizer, settings: OptimizerSettings, dof: int) -> None:
    """Raise :class:`SettingsError` if a run of ``settings`` on ``dof`` variables cannot fit in memory.

    The estimate is :data:`_ARRAYS_PER_INDIVIDUAL` arrays of N x D float64 (N the larger of the
    population and the initial size) plus the history of Gmax + 1 values, against
    :func:`coopik._core.memory.available_memory` (no check where the system does not say, or below 64 MiB).
    """
    n = max(int(settings.population), int(opt.initial_size(settings)))
    population = 8 * (_ARRAYS_PER_INDIVIDUAL * n * dof + 4 * n)
    history = 8 * (int(settings.max_generations) + 1)
    need = population + history
    if need < 2**26:
        return
    available = memory.available_memory()  # through the module: tests stand in a small machine
    if available is None or need <= available:
        return
    field_name = "population" if population >= history else "max_generations"
    value = n if field_name == "population" else int(settings.max_generations)
    raise SettingsError(
        f"'{field_name}' {value} for {dof} variables needs about {memory.bytes_text(need)} of memory, "
        f"more than the {memory.bytes_text(available)} available; choose a smaller {field_name}",
        field=field_name,
    )


def check_settings(opt: Optimizer, settings: object) -> None:
    """Raise :class:`SettingsError` (field ``"settings"``) unless ``settings`` is an instance of ``opt``'s settings class."""
    if not isinstance(settings, opt.settings_class):
        raise SettingsError(
            f"settings for '{opt.name}' must be {opt.settings_class.__name__} (see coopik.optimizers.make_settings), "
            f"got {type(settings).__name__}",
            field="settings",
        )


def settings_from(cls: type, algorithm: str, values: dict[str, Any]) -> Any:
    """An instance of the settings dataclass ``cls`` from keyword values, with a clear error for unknown keys.

    Used for every settings class, of the optimizers and of the solvers.

    Args:
        cls: the settings dataclass.
        algorithm: the algorithm's name, for the error message.
        values: the settings by field name.

    Raises:
        SettingsError: an unknown key (``field`` is the first one, ``choices`` the valid
            fields), or a value the settings class rejects.
    """
    known = [f.name for f in fields(cls)]
    unknown = [k for k in values if k not in known]
    if unknown:
        raise SettingsError(
            f"unknown setting(s) {', '.join(unknown)} for '{algorithm}'; valid: {', '.join(known)}",
            field=unknown[0],
            choices=known,
        )
    return cls(**values)


def make_settings(algorithm: str, **values: Any) -> OptimizerSettings:
    """Settings of ``algorithm`` from keyword values, with a clear error for unknown keys."""
    return settings_from(get(algorithm).settings_class, algorithm, values)


@njit(cache=True, nogil=True)
def greedy_init(X0, f0, params, rng):
    """State of a population with greedy one-to-one replacement: ``(X, f, best index (1,))``."""
    best = np.zeros(1, dtype=np.int64)
    best[0] = np.argmin(f0)
    return X0.copy(), f0.copy(), best


@njit(cache=True, nogil=True)
def greedy_tell(state, U, fU, params, g, rng):
    """Greedy selection (paper eq. 21): trial i replaces individual i if it is no worse."""
    X, f, best = state
    for i in range(X.shape[0]):
        if fU[i] <= f[i]:
            X[i] = U[i]
            f[i] = fU[i]
    best[0] = np.argmin(f)
