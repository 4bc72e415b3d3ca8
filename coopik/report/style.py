"""Names, colours and order of the algorithms, paths and end-effectors in tables and figures.

The paper's algorithms and paths come first, in the paper's order (:data:`coopik.paper.ALGORITHMS`,
:data:`coopik.paper.PATHS`); any others follow in the order they were given.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from coopik import paper
from coopik._core.point_times import SHARED_TIME_ALGORITHMS, time_note

__all__ = [
    "ALGORITHM_LABELS",
    "Results",
    "Runs",
    "algorithm_label",
    "algorithm_color",
    "ee_color",
    "ordered",
    "algorithms_of",
    "paths_of",
    "path_label",
    "SHARED_TIME_ALGORITHMS",
    "time_note",
]

ALGORITHM_LABELS: dict[str, str] = {
    "cfpso": "CFPSO",
    "fpa": "FPA",
    "sde": "SDE",
    "kabc": "KABC",
    "de": "DE",
    "hybrid": "hybrid",
    "lm": "LM",
}

_ALGORITHM_COLORS = {
    "cfpso": "tab:red",
    "fpa": "tab:orange",
    "sde": "tab:blue",
    "kabc": "tab:green",
    "de": "tab:purple",
    "hybrid": "tab:brown",
    "lm": "tab:olive",
}
_EE_COLORS = ("tab:blue", "tab:red", "tab:green", "tab:purple")

Results = Mapping[str, Mapping[str, Any]]  # results[algorithm][path]
Runs = Mapping[str, Sequence[Any]]  # runs[path] = [result, ...]


def algorithm_label(algorithm: str) -> str:
    """The algorithm's name in tables and legends (``sde`` -> ``SDE``)."""
    return ALGORITHM_LABELS.get(algorithm, algorithm.upper())


def algorithm_color(algorithm: str, i: int = 0) -> str:
    """The algorithm's colour; one of matplotlib's cycle, by ``i``, for an algorithm without one."""
    return _ALGORITHM_COLORS.get(algorithm, f"C{i % 10}")


def ee_color(e: int) -> str:
    """The colour of end-effector ``e`` (0 = the master)."""
    return _EE_COLORS[e % len(_EE_COLORS)]


def ordered(names: Iterable[str], reference: Sequence[str]) -> list[str]:
    """``names`` without repeats, those in ``reference`` first and in its order."""
    names = list(dict.fromkeys(names))
    return [n for n in reference if n in names] + [n for n in names if n not in reference]


def algorithms_of(results: Results) -> list[str]:
    """The algorithms of ``results[algorithm][path]``, the paper's first."""
    return ordered(results, paper.ALGORITHMS)


def paths_of(results: Results) -> list[str]:
    """Every path of ``results[algorithm][path]``, the paper's first."""
    return ordered((p for per_path in results.values() for p in per_path), paper.PATHS)


def path_label(path: str) -> str:
    """A path's name, numbered as in the paper's captions for the paper's four (``1 sinusoidal``)."""
    return f"{paper.PATHS.index(path) + 1} {path}" if path in paper.PATHS else path
