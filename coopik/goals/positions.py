"""The targets of a tracked path: the master's points and the followers' offsets, fixed or per point.

A path of M points gives the master end-effector's targets ``p_1*(k)`` (M, 3); the others'
are ``p_k* = p_1* + relative``, where ``relative`` is either one (n_ee - 1, 3) set of world
offsets for every point (the paper's fixed vector) or an (M, n_ee - 1, 3) set per point (an
object that turns, see :func:`coopik.poses.master_and_relative`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from coopik.exceptions import InputError
from coopik.model.kinematics.compiled import all_finite

__all__ = ["real_array", "checked_vector", "relative_array", "relative_for_path", "stacked_targets", "relative_at"]


def _not_real(value) -> str | None:
    """The first entry of ``value`` that float64 would take silently but is no real number: a bool or a complex."""
    if isinstance(value, np.ndarray):
        if value.dtype.kind == "b":
            return "a bool"
        if value.dtype.kind == "c":
            return "a complex number"
        if value.dtype != object:
            return None
        value = value.tolist()
    if isinstance(value, (list, tuple)):
        return next((found for v in value if (found := _not_real(v)) is not None), None)
    if isinstance(value, (bool, np.bool_)):
        return f"a bool ({value!r})"
    if isinstance(value, (complex, np.complexfloating)):
        return f"a complex number ({value!r})"
    return None


def real_array(value: Any, name: str, expected: str) -> np.ndarray:
    """``value`` as a float64 array, refusing what numpy converts without a word.

    ``True`` would become 1.0 m and ``1+2j`` lose its imaginary part with only a warning.

    Args:
        value: the numbers, as given.
        name: the argument, for the message.
        expected: what it should be, e.g. ``"3 numbers [m]"``.

    Raises:
        InputError: a bool or complex entry, or something that is not numbers at all.
    """
    culprit = _not_real(value)
    if culprit is not None:
        raise InputError(f"{name} must be {expected} (real: no bool, no complex), got {culprit}", name=name)
    try:
        return np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be {expected}, got {value!r}", name=name) from None


def checked_vector(value: Any, shape: tuple[int, ...], name: str) -> np.ndarray:
    """``value`` as a C-contiguous float64 array of ``shape``, or an :class:`InputError` naming ``name``."""
    arr = real_array(value, name, f"numbers of shape {shape}")
    if arr.shape != shape:
        raise InputError(f"{name} must have shape {shape}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{name} has NaN or infinite entries: {arr.tolist()}")
    return np.ascontiguousarray(arr)


def relative_array(relative: Any, n_ee: int) -> np.ndarray:
    """``relative`` as an (n_ee - 1, 3) array [m]; a flat vector of 3 (n_ee - 1) numbers is accepted."""
    if (
        isinstance(relative, np.ndarray)
        and relative.shape == (n_ee - 1, 3)
        and relative.dtype == np.float64
        and relative.flags.c_contiguous
        and all_finite(relative)
    ):
        return relative  # already what a solve needs: no copy, no conversion
    arr = real_array(relative, "relative", f"numbers of shape ({n_ee - 1}, 3)")
    if arr.ndim == 1 and arr.size == 3 * (n_ee - 1):
        arr = arr.reshape(n_ee - 1, 3)
    return checked_vector(arr, (n_ee - 1, 3), "relative (one row p_k* - p_1* per non-master end-effector)")


def relative_for_path(relative: Any, n_ee: int, points: int) -> np.ndarray:
    """``relative`` checked for a path of ``points`` points: (n_ee - 1, 3), or (points, n_ee - 1, 3).

    Raises:
        InputError: another shape, or entries that are not finite numbers.
    """
    if np.ndim(relative) != 3:
        return relative_array(relative, n_ee)
    arr = np.ascontiguousarray(
        real_array(relative, "relative", f"numbers of shape ({n_ee - 1}, 3) or ({points}, {n_ee - 1}, 3)")
    )
    if arr.shape != (points, n_ee - 1, 3):
        raise InputError(
            f"relative per point must have shape ({points}, {n_ee - 1}, 3) (one row p_k* - p_1* per "
            f"non-master end-effector at each of the {points} path points), got {arr.shape}",
            name="relative",
        )
    bad = ~np.isfinite(arr).all(axis=(1, 2))
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise InputError(f"relative at path point {k} is not finite: {arr[k].tolist()}", name="relative")
    return arr


def stacked_targets(path: np.ndarray, relative: np.ndarray) -> np.ndarray:
    """(M, n_ee, 3) every end-effector's target at every point [m]: the master's, then ``path + relative``."""
    offsets = relative if relative.ndim == 3 else relative[None]
    return np.concatenate([path[:, None, :], path[:, None, :] + offsets], axis=1)


def relative_at(relative: np.ndarray, start: int, stop: int) -> np.ndarray:
    """The offsets of points ``start .. stop - 1``: the fixed ones, or that slice of the per-point ones."""
    return relative[start:stop] if relative.ndim == 3 else relative
