"""The paper's four reference paths (reconstruction §5.5) and their ``task.path`` specs.

With their default arguments they follow the reconstruction exactly: with
``s_k = (k - 1) / (M - 1)``, ``k = 1..M``, the world frame on the floor and ``z = 0.35`` m,

1. sinusoidal: ``[0.3 + 0.6 s, 0.15 sin(4 pi s), z]``;
2. circular: ``[0.6 + 0.2 cos(2 pi s), 0.2 sin(2 pi s), z]``;
3. trapezoidal: the closed polygon (0.4, -0.2) -> (0.8, -0.2) -> (0.7, 0.2) -> (0.5, 0.2)
   -> (0.4, -0.2), sampled at equal arc length ``L_k = s_k P`` with ``P = 0.6 + 2 sqrt(0.17)``;
4. rose: ``phi = 2 pi s``, ``r = 0.2 cos(2 phi)``, ``[0.6 + r cos(phi), r sin(phi), z]``.
"""

from __future__ import annotations

import numbers
from collections.abc import Sequence
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
from pydantic import Field, StrictInt

from coopik.exceptions import InputError
from coopik.paths import sampling
from coopik.paths.registry import PathSpec, path_type, register
from coopik.paths.schema import Count, Pair, PositiveReal, Real

__all__ = [
    "DEFAULT_Z",
    "TRAPEZOID_CORNERS",
    "sinusoidal",
    "circular",
    "trapezoidal",
    "rose",
    "CurvePath",
    "SinusoidalPath",
    "CircularPath",
    "TrapezoidalPath",
    "RosePath",
]

DEFAULT_Z = 0.35  # [m] height of every paper path above the floor (reconstruction §5.5)

# Corners of the paper's trapezoid in the order it is traversed; the first is repeated at the
# end so that the polygon is closed and the path ends where it starts.
TRAPEZOID_CORNERS: tuple[tuple[float, float], ...] = (  # [m] (x, y)
    (0.4, -0.2),
    (0.8, -0.2),
    (0.7, 0.2),
    (0.5, 0.2),
    (0.4, -0.2),
)


def sinusoidal(
    points: int = 200,
    *,
    z: float = DEFAULT_Z,
    x_start: float = 0.3,
    length: float = 0.6,
    amplitude: float = 0.15,
    periods: float = 2.0,
) -> np.ndarray:
    """The paper's sinusoidal path: ``[x_start + length s, amplitude sin(2 pi periods s), z]``.

    Args:
        points: M, the number of points (>= 2).
        z: height [m].
        x_start: x of the first point [m].
        length: extent along x [m].
        amplitude: half the extent along y [m].
        periods: number of full sine periods (2 gives the paper's ``sin(4 pi s)``).

    Returns:
        (M, 3) positions [m].

    Raises:
        InputError: ``points < 2`` or a non-finite parameter.
    """
    m = sampling.count(points, "points")
    z = sampling.finite(z, "z")
    x_start, length = sampling.finite(x_start, "x_start"), sampling.finite(length, "length")
    amplitude, periods = sampling.finite(amplitude, "amplitude"), sampling.finite(periods, "periods")
    s = sampling.parameter(m)
    return sampling.stack(x_start + length * s, amplitude * np.sin(2.0 * np.pi * periods * s), z)


def _around_centre(
    points: object, center: object, radius: object, z: object
) -> tuple[float, float, float, float, np.ndarray]:
    """The checked ``(cx, cy, radius, z)`` of a curve around a centre, and its angle ``phi = 2 pi s`` (M,)."""
    m = sampling.count(points, "points")
    cx, cy = sampling.pair(center, "center")
    radius = sampling.positive(radius, "radius")
    z = sampling.finite(z, "z")
    return cx, cy, radius, z, 2.0 * np.pi * sampling.parameter(m)


def circular(
    points: int = 200,
    *,
    center: Sequence[float] = (0.6, 0.0),
    radius: float = 0.2,
    z: float = DEFAULT_Z,
    turns: int = 1,
) -> np.ndarray:
    """The paper's circle: ``[cx + radius cos(2 pi n s), cy + radius sin(2 pi n s), z]``, counter-clockwise.

    Args:
        points: M, the number of points (>= 2); the last point repeats the first.
        center: (x, y) of the centre [m].
        radius: radius [m] (> 0).
        z: height [m].
        turns: n, how many times the path goes around (the paper's: 1).

    Returns:
        (M, 3) positions [m].

    Raises:
        InputError: ``points < 2``, a non-positive radius or a non-finite parameter.
    """
    cx, cy, radius, z, phi = _around_centre(points, center, radius, z)
    if isinstance(turns, bool) or not isinstance(turns, numbers.Integral) or turns < 1:
        raise InputError(f"turns must be an integer >= 1, got {turns!r}", name="turns")
    if turns != 1:  # the paper's circle keeps its own numbers
        phi = phi * turns
    return sampling.stack(cx + radius * np.cos(phi), cy + radius * np.sin(phi), z)


def trapezoidal(
    points: int = 200,
    *,
    z: float = DEFAULT_Z,
    corners: Sequence[Sequence[float]] = TRAPEZOID_CORNERS,
) -> np.ndarray:
    """The paper's trapezoid, sampled at equal arc length ``L_k = s_k P`` along its perimeter P.

    With the default corners ``P = 0.6 + 2 sqrt(0.17) = 1.42462`` m. The samples generally miss
    the corners themselves (except the first, which is also the last), as in the paper's
    definition; the path still has the corners' velocity discontinuities.

    Args:
        points: M, the number of points (>= 2).
        z: height [m].
        corners: (x, y) vertices [m] in traversal order; repeat the first at the end for a closed
            polygon.

    Returns:
        (M, 3) positions [m].

    Raises:
        InputError: ``points < 2``, fewer than 2 corners or a non-finite value.
    """
    m = sampling.count(points, "points")
    z = sampling.finite(z, "z")
    xy = sampling.finite_rows(corners, "corners", 2, 2, "K", "a sequence of (x, y) pairs [m]")
    return sampling.arclength_resample(np.column_stack([xy, np.full(xy.shape[0], z)]), m, "corners")


def rose(
    points: int = 200,
    *,
    center: Sequence[float] = (0.6, 0.0),
    radius: float = 0.2,
    z: float = DEFAULT_Z,
) -> np.ndarray:
    """The paper's four-petal rose: ``phi = 2 pi s``, ``r = radius cos(2 phi)``.

    The point is ``[cx + r cos(phi), cy + r sin(phi), z]``; it passes through the centre four
    times (at ``phi = pi/4, 3 pi/4, 5 pi/4, 7 pi/4``).

    Args:
        points: M, the number of points (>= 2).
        center: (x, y) of the centre [m].
        radius: petal length [m] (> 0).
        z: height [m].

    Returns:
        (M, 3) positions [m].

    Raises:
        InputError: ``points < 2``, a non-positive radius or a non-finite parameter.
    """
    cx, cy, radius, z, phi = _around_centre(points, center, radius, z)
    r = radius * np.cos(2.0 * phi)
    return sampling.stack(cx + r * np.cos(phi), cy + r * np.sin(phi), z)


# ---- task.path specs ---------------------------------------------------------------------


class CurvePath(PathSpec):
    """``task.path`` of a registered curve: ``points`` and ``z``, and the curve's own options."""

    type: str
    points: Count = 200  # M
    z: Real = DEFAULT_Z  # [m]

    def generate(self, folder: Path) -> np.ndarray:
        """The curve's function of ``points`` and the spec's other keys (``folder`` is not used)."""
        curve = path_type(self.type).curve
        assert curve is not None, f"path type {self.type!r} is registered without its curve"
        return curve(self.points, **self.model_dump(exclude={"type", "points"}))


class SinusoidalPath(CurvePath):
    """``task.path`` of type ``sinusoidal`` (reconstruction §5.5, path 1)."""

    type: Literal["sinusoidal"]


class CircularPath(CurvePath):
    """``task.path`` of type ``circular`` (reconstruction §5.5, path 2)."""

    type: Literal["circular"]
    center: Pair = [0.6, 0.0]  # [m] (x, y)
    radius: PositiveReal = 0.2  # [m]
    turns: Annotated[StrictInt, Field(ge=1, le=1000)] = 1  # times around (the paper's: 1)


class TrapezoidalPath(CurvePath):
    """``task.path`` of type ``trapezoidal`` (reconstruction §5.5, path 3)."""

    type: Literal["trapezoidal"]


class RosePath(CurvePath):
    """``task.path`` of type ``rose`` (reconstruction §5.5, path 4)."""

    type: Literal["rose"]
    center: Pair = [0.6, 0.0]  # [m] (x, y)
    radius: PositiveReal = 0.2  # [m] petal length


register(SinusoidalPath, curve=sinusoidal, paper=True)
register(CircularPath, curve=circular, paper=True)
register(TrapezoidalPath, curve=trapezoidal, paper=True)
register(RosePath, curve=rose, paper=True)
