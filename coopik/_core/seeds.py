"""Seeds for every stochastic run: a seed, a Generator or None, as a Generator or as a reproducible int."""

from __future__ import annotations

from typing import TypeAlias

import numpy as np

from coopik.exceptions import InputError

__all__ = ["Seed", "as_generator", "as_seed"]

# what an ``rng`` argument takes: a seed (an int >= 0), a Generator, or None (fresh entropy)
Seed: TypeAlias = np.random.Generator | int | None


def _check_seed(rng) -> None:
    if isinstance(rng, bool) or not isinstance(rng, (int, np.integer)) or rng < 0:
        raise InputError(f"rng must be a seed (an int >= 0), a numpy.random.Generator or None, got {rng!r}", name="rng")


def as_generator(rng: Seed) -> np.random.Generator:
    """A ``numpy.random.Generator`` from a seed (int >= 0), a Generator or None (fresh entropy)."""
    if isinstance(rng, np.random.Generator):
        return rng
    if rng is not None:
        _check_seed(rng)
    return np.random.default_rng(rng)


def as_seed(rng: Seed) -> int:
    """An int seed that reproduces a run: the seed itself, one drawn from a Generator, or fresh entropy."""
    if isinstance(rng, np.random.Generator):
        return int(rng.integers(0, 2**63))
    if rng is None:
        return int(np.random.SeedSequence().entropy % 2**63)  # type: ignore[operator]  # drawn entropy is an int
    _check_seed(rng)
    return int(rng)
