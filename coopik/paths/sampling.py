"""Checks and sampling shared by every path type: point counts, numbers, (M, 3) arrays, resampling.

A path has at most :data:`MAX_POINTS` points (a million: 17 minutes of motion sampled at
1 kHz; the paper's paths have 200). More is refused with an :class:`InputError` naming the
argument and the cap before anything is allocated, rather than a ``MemoryError``.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from typing import Literal

import numpy as np

from coopik.exceptions import InputError

__all__ = [
    "MAX_POINTS",
    "MODES",
    "Mode",
    "count",
    "finite",
    "pair",
    "positive",
    "mode",
    "parameter",
    "stack",
    "as_points",
    "finite_rows",
    "arclength_resample",
    "linear_resample",
    "polyline_length",
]

# The most points a path may have: 1 kHz for 17 minutes. The path alone is then 24 MB and a
# tracked run about 1 GB; 10^12 points would be petabytes, a typo rather than a path.
MAX_POINTS = 1_000_000

Mode = Literal["linear", "arclength"]
MODES = ("linear", "arclength")


def count(value: object, name: str) -> int:
    """``value`` as a number of points: an integer in [2, :data:`MAX_POINTS`].

    Raises:
        InputError: not an integer (a bool included), below 2 or above the cap (``name`` is named).
    """
    # bool is an Integral too, but `points=True` is always a mistake.
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise InputError(f"{name} must be an integer >= 2, got {value!r}", name=name)
    if value < 2:
        raise InputError(f"{name} must be >= 2 (a path needs a first and a last point), got {value}", name=name)
    if value > MAX_POINTS:  # type: ignore[operator]  # an Integral compares with an int; before numpy is asked for the memory
        raise InputError(f"{name} must be at most {MAX_POINTS} (coopik.paths.MAX_POINTS), got {value}", name=name)
    return int(value)


def finite(value: object, name: str) -> float:
    """``value`` as a finite float.

    Raises:
        InputError: not a real number (a bool included), or NaN or infinite.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InputError(f"{name} must be a real number, got {value!r}", name=name)
    value = float(value)
    if not math.isfinite(value):
        raise InputError(f"{name} must be finite, got {value}", name=name)
    return value


def pair(value: object, name: str) -> tuple[float, float]:
    """``value`` as two finite floats (x, y).

    Raises:
        InputError: not two finite numbers.
    """
    try:
        items = list(value)  # type: ignore[call-overload]
    except TypeError:
        raise InputError(f"{name} must be two numbers (x, y), got {value!r}", name=name) from None
    if len(items) != 2:
        raise InputError(f"{name} must be two numbers (x, y), got {len(items)}: {value!r}", name=name)
    return finite(items[0], f"{name}[0]"), finite(items[1], f"{name}[1]")


def positive(value: object, name: str) -> float:
    """``value`` as a finite float > 0.

    Raises:
        InputError: not a finite number, or not above 0.
    """
    value = finite(value, name)
    if value <= 0.0:
        raise InputError(f"{name} must be > 0, got {value}", name=name)
    return value


def mode(value: object) -> Mode:
    """``value`` as a resampling mode, one of :data:`MODES`.

    Raises:
        InputError: another value.
    """
    if value not in MODES:
        raise InputError(f"mode must be one of {', '.join(MODES)}, got {value!r}", name="mode")
    return value  # type: ignore[return-value]


def parameter(points: int) -> np.ndarray:
    """The paper's ``s_k = (k - 1) / (M - 1)``, k = 1..M: ``points`` values from 0 to 1."""
    # linspace gives exactly 0 and 1 at the ends.
    return np.linspace(0.0, 1.0, points)


def stack(x: np.ndarray, y: np.ndarray, z: float | np.ndarray) -> np.ndarray:
    """The (M, 3) array [m] of the coordinates x, y (M,) and z (a height or (M,))."""
    out = np.empty((x.shape[0], 3))
    out[:, 0] = x
    out[:, 1] = y
    out[:, 2] = z
    return out


def as_points(points_xyz: object, name: str) -> np.ndarray:
    """``points_xyz`` as an (M, 3) float array, M >= 2, every value finite.

    Raises:
        InputError: not numbers, the wrong shape, fewer than 2 points or a non-finite value
            (the message names the first such point's index).
    """
    try:
        arr = np.array(points_xyz, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be an (M, 3) array of numbers [m]", name=name) from None
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise InputError(f"{name} must have shape (M, 3), got {arr.shape}", name=name)
    if arr.shape[0] < 2:
        raise InputError(f"{name} must hold at least 2 points, got {arr.shape[0]}", name=name)
    bad = np.flatnonzero(~np.all(np.isfinite(arr), axis=1))
    if bad.size:
        raise InputError(
            f"{name} has NaN or infinite values at point index {int(bad[0])}: {arr[bad[0]].tolist()}", name=name
        )
    return arr


def finite_rows(value: object, name: str, columns: int, least: int, rows: str, what: str) -> np.ndarray:
    """``value`` as a new float array of shape (K >= ``least``, ``columns``), every value finite.

    Args:
        value: the array-like.
        name: the argument, for the messages.
        columns: how many columns.
        least: the fewest rows.
        rows: what the messages call the number of rows, e.g. ``"K"``.
        what: what ``value`` must be, for the message when it is not numbers.

    Raises:
        InputError: not numbers, another shape or a NaN or infinite value.
    """
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be {what}", name=name) from None
    if arr.ndim != 2 or arr.shape[1] != columns or arr.shape[0] < least:
        raise InputError(f"{name} must have shape ({rows} >= {least}, {columns}), got {arr.shape}", name=name)
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{name} has NaN or infinite values", name=name)
    return arr


def arclength_resample(vertices: np.ndarray, samples: int, name: str = "waypoints") -> np.ndarray:
    """``samples`` points at equal arc length along the polyline through ``vertices`` (W, 3).

    Raises:
        InputError: the vertices all coincide (``name`` is the argument that gave them).
    """
    seg = np.linalg.norm(np.diff(vertices, axis=0), axis=1)
    # Repeated vertices give zero-length segments; np.interp needs strictly increasing knots.
    keep = np.concatenate(([True], seg > 0.0))
    vertices = vertices[keep]
    cumulative = np.concatenate(([0.0], np.cumsum(seg[seg > 0.0])))
    total = cumulative[-1]
    if total <= 0.0:
        raise InputError(
            "the waypoints all coincide: a path of zero length cannot be resampled by arc length", name=name
        )
    targets = parameter(samples) * total  # L_k = s_k * P
    out = np.column_stack([np.interp(targets, cumulative, vertices[:, c]) for c in range(3)])
    # Interpolation round-off must not move the ends off the given first and last points.
    out[0], out[-1] = vertices[0], vertices[-1]
    return out


def linear_resample(vertices: np.ndarray, samples: int) -> np.ndarray:
    """``samples`` points uniform in the polyline parameter t in [0, W - 1] (one unit per segment)."""
    knots = np.arange(vertices.shape[0], dtype=np.float64)
    t = parameter(samples) * (vertices.shape[0] - 1)
    out = np.column_stack([np.interp(t, knots, vertices[:, c]) for c in range(3)])
    out[0], out[-1] = vertices[0], vertices[-1]
    return out


def polyline_length(points_xyz: Sequence[Sequence[float]] | np.ndarray) -> float:
    """Length [m] of the polyline through the (M, 3) points, in order.

    Raises:
        InputError: not an (M >= 2, 3) array of finite numbers.
    """
    arr = as_points(points_xyz, "points_xyz")
    return float(np.linalg.norm(np.diff(arr, axis=0), axis=1).sum())
