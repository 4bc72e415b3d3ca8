"""Reference paths for the master end-effector.

The four paper paths follow reconstruction §5.5 exactly with their default arguments: with
``s_k = (k - 1) / (M - 1)``, ``k = 1..M``, the world frame on the floor and ``z = 0.35`` m,

1. sinusoidal: ``[0.3 + 0.6 s, 0.15 sin(4 pi s), z]``;
2. circular: ``[0.6 + 0.2 cos(2 pi s), 0.2 sin(2 pi s), z]``;
3. trapezoidal: the closed polygon (0.4, -0.2) -> (0.8, -0.2) -> (0.7, 0.2) -> (0.5, 0.2)
   -> (0.4, -0.2), sampled at equal arc length ``L_k = s_k P`` with ``P = 0.6 + 2 sqrt(0.17)``;
4. rose: ``phi = 2 pi s``, ``r = 0.2 cos(2 phi)``, ``[0.6 + r cos(phi), r sin(phi), z]``.

User paths come from waypoints (:func:`waypoints`) or a CSV file (:func:`from_csv`). Every
function returns an ``(M, 3)`` float array of positions in metres in the world frame.

A path has at most :data:`MAX_POINTS` points (a million: 17 minutes of motion sampled at
1 kHz; the paper's paths have 200). More is refused with an :class:`InputError` naming
``points`` and the cap before anything is allocated, rather than a ``MemoryError``
(a tracked run keeps about a kilobyte per point, see :func:`coopik.task.Task.initial_x`).
"""

from __future__ import annotations

import csv
import math
import numbers
import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Literal

import numpy as np

from .exceptions import InputError

__all__ = [
    "PAPER_PATHS",
    "TRAPEZOID_CORNERS",
    "DEFAULT_Z",
    "MAX_POINTS",
    "sinusoidal",
    "circular",
    "trapezoidal",
    "rose",
    "waypoints",
    "from_csv",
    "to_csv",
    "polyline_length",
    "get",
    "names",
]

DEFAULT_Z = 0.35  # [m] height of every paper path above the floor (reconstruction §5.5)

# The most points a path may have: 1 kHz for 17 minutes. The path alone is then 24 MB and a
# tracked run about 1 GB; 10^12 points would be petabytes, a typo rather than a path.
MAX_POINTS = 1_000_000

# Corners of the paper's trapezoid in the order it is traversed; the first is repeated at the
# end so that the polygon is closed and the path ends where it starts.
TRAPEZOID_CORNERS: tuple[tuple[float, float], ...] = (  # [m] (x, y)
    (0.4, -0.2),
    (0.8, -0.2),
    (0.7, 0.2),
    (0.5, 0.2),
    (0.4, -0.2),
)

Mode = Literal["linear", "arclength"]
_MODES = ("linear", "arclength")


# ---- validation helpers ------------------------------------------------------------------


def _count(value: object, name: str) -> int:
    # bool is an Integral too, but `points=True` is always a mistake.
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise InputError(f"{name} must be an integer >= 2, got {value!r}")
    if value < 2:
        raise InputError(f"{name} must be >= 2 (a path needs a first and a last point), got {value}")
    if value > MAX_POINTS:  # before numpy is asked for the memory
        raise InputError(f"{name} must be at most {MAX_POINTS} (coopik.paths.MAX_POINTS), got {value}")
    return int(value)


def available_memory() -> int | None:
    """Bytes of memory the system says are still available to allocate, or None if it does not say.

    Linux: ``MemAvailable`` of ``/proc/meminfo``, and no more than the room left under the
    cgroup's ``memory.max`` (a container's limit). Elsewhere ``SC_AVPHYS_PAGES`` where it exists.
    Size checks (paths, populations, runs) compare their estimates with it; None skips them.
    """
    found = None
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    found = int(line.split()[1]) * 1024
                    break
    except (OSError, ValueError, IndexError):
        pass
    if found is None:
        try:
            found = os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
        except (AttributeError, ValueError, OSError):
            pass
    try:
        limit = Path("/sys/fs/cgroup/memory.max").read_text().strip()
        if limit != "max":
            room = int(limit) - int(Path("/sys/fs/cgroup/memory.current").read_text())
            found = room if found is None else min(found, room)
    except (OSError, ValueError):
        pass
    return None if found is None else max(int(found), 0)


def _bytes_text(nbytes: float) -> str:
    """A byte count for messages: ``512 MiB``, ``7.3 GiB``, ``1.2e+06 TiB``."""
    for unit, size in (("TiB", 2**40), ("GiB", 2**30)):
        if nbytes >= size:
            return f"{nbytes / size:.3g} {unit}"
    return f"{nbytes / 2**20:.3g} MiB"


def _finite(value: object, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InputError(f"{name} must be a real number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise InputError(f"{name} must be finite, got {value}")
    return value


def _pair(value: object, name: str) -> tuple[float, float]:
    try:
        items = list(value)  # type: ignore[call-overload]
    except TypeError:
        raise InputError(f"{name} must be two numbers (x, y), got {value!r}") from None
    if len(items) != 2:
        raise InputError(f"{name} must be two numbers (x, y), got {len(items)}: {value!r}")
    return _finite(items[0], f"{name}[0]"), _finite(items[1], f"{name}[1]")


def _positive(value: object, name: str) -> float:
    value = _finite(value, name)
    if value <= 0.0:
        raise InputError(f"{name} must be > 0, got {value}")
    return value


def _mode(mode: object) -> Mode:
    if mode not in _MODES:
        raise InputError(f"mode must be one of {', '.join(_MODES)}, got {mode!r}")
    return mode  # type: ignore[return-value]


def _s(points: int) -> np.ndarray:
    # s_k = (k - 1) / (M - 1): linspace gives exactly 0 and 1 at the ends.
    return np.linspace(0.0, 1.0, points)


def _stack(x: np.ndarray, y: np.ndarray, z: float | np.ndarray) -> np.ndarray:
    out = np.empty((x.shape[0], 3))
    out[:, 0] = x
    out[:, 1] = y
    out[:, 2] = z
    return out


def _as_points(points_xyz: object, name: str) -> np.ndarray:
    try:
        arr = np.array(points_xyz, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be an (M, 3) array of numbers [m]") from None
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise InputError(f"{name} must have shape (M, 3), got {arr.shape}")
    if arr.shape[0] < 2:
        raise InputError(f"{name} must hold at least 2 points, got {arr.shape[0]}")
    bad = np.flatnonzero(~np.all(np.isfinite(arr), axis=1))
    if bad.size:
        raise InputError(f"{name} has NaN or infinite values at point index {int(bad[0])}: {arr[bad[0]].tolist()}")
    return arr


def _arclength_resample(vertices: np.ndarray, samples: int) -> np.ndarray:
    """``samples`` points at equal arc length along the polyline through ``vertices``."""
    seg = np.linalg.norm(np.diff(vertices, axis=0), axis=1)
    # Repeated vertices give zero-length segments; np.interp needs strictly increasing knots.
    keep = np.concatenate(([True], seg > 0.0))
    vertices = vertices[keep]
    cumulative = np.concatenate(([0.0], np.cumsum(seg[seg > 0.0])))
    total = cumulative[-1]
    if total <= 0.0:
        raise InputError("the waypoints all coincide: a path of zero length cannot be resampled by arc length")
    targets = _s(samples) * total  # L_k = s_k * P
    out = np.column_stack([np.interp(targets, cumulative, vertices[:, c]) for c in range(3)])
    # Interpolation round-off must not move the ends off the given first and last points.
    out[0], out[-1] = vertices[0], vertices[-1]
    return out


def _linear_resample(vertices: np.ndarray, samples: int) -> np.ndarray:
    """``samples`` points uniform in the polyline parameter t in [0, W - 1] (one unit per segment)."""
    knots = np.arange(vertices.shape[0], dtype=np.float64)
    t = _s(samples) * (vertices.shape[0] - 1)
    out = np.column_stack([np.interp(t, knots, vertices[:, c]) for c in range(3)])
    out[0], out[-1] = vertices[0], vertices[-1]
    return out


# ---- the paper's paths -------------------------------------------------------------------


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
    m = _count(points, "points")
    z = _finite(z, "z")
    x_start, length = _finite(x_start, "x_start"), _finite(length, "length")
    amplitude, periods = _finite(amplitude, "amplitude"), _finite(periods, "periods")
    s = _s(m)
    return _stack(x_start + length * s, amplitude * np.sin(2.0 * np.pi * periods * s), z)


def circular(
    points: int = 200,
    *,
    center: Sequence[float] = (0.6, 0.0),
    radius: float = 0.2,
    z: float = DEFAULT_Z,
) -> np.ndarray:
    """The paper's circle: ``[cx + radius cos(2 pi s), cy + radius sin(2 pi s), z]``, counter-clockwise.

    Args:
        points: M, the number of points (>= 2); the last point repeats the first.
        center: (x, y) of the centre [m].
        radius: radius [m] (> 0).
        z: height [m].

    Returns:
        (M, 3) positions [m].

    Raises:
        InputError: ``points < 2``, a non-positive radius or a non-finite parameter.
    """
    m = _count(points, "points")
    cx, cy = _pair(center, "center")
    radius = _positive(radius, "radius")
    z = _finite(z, "z")
    phi = 2.0 * np.pi * _s(m)
    return _stack(cx + radius * np.cos(phi), cy + radius * np.sin(phi), z)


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
    m = _count(points, "points")
    z = _finite(z, "z")
    try:
        xy = np.array(corners, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError("corners must be a sequence of (x, y) pairs [m]") from None
    if xy.ndim != 2 or xy.shape[1] != 2 or xy.shape[0] < 2:
        raise InputError(f"corners must have shape (K >= 2, 2), got {xy.shape}")
    if not np.all(np.isfinite(xy)):
        raise InputError("corners has NaN or infinite values")
    return _arclength_resample(np.column_stack([xy, np.full(xy.shape[0], z)]), m)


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
    m = _count(points, "points")
    cx, cy = _pair(center, "center")
    radius = _positive(radius, "radius")
    z = _finite(z, "z")
    phi = 2.0 * np.pi * _s(m)
    r = radius * np.cos(2.0 * phi)
    return _stack(cx + r * np.cos(phi), cy + r * np.sin(phi), z)


def polyline_length(points_xyz: Sequence[Sequence[float]] | np.ndarray) -> float:
    """Length [m] of the polyline through the (M, 3) points, in order."""
    arr = _as_points(points_xyz, "points_xyz")
    return float(np.linalg.norm(np.diff(arr, axis=0), axis=1).sum())


PAPER_PATHS: dict[str, Callable[..., np.ndarray]] = {
    "sinusoidal": sinusoidal,
    "circular": circular,
    "trapezoidal": trapezoidal,
    "rose": rose,
}


def names() -> list[str]:
    """The paper paths' names, in the paper's order (1 sinusoidal … 4 rose)."""
    return list(PAPER_PATHS)


def get(name: str) -> Callable[..., np.ndarray]:
    """The paper path function called ``name``.

    Raises:
        InputError: an unknown name (the message lists the valid ones).
    """
    try:
        return PAPER_PATHS[name]
    except (KeyError, TypeError):
        raise InputError(f"unknown path {name!r}; the paper paths are: {', '.join(PAPER_PATHS)}") from None


# ---- user paths --------------------------------------------------------------------------


def waypoints(
    points_xyz: Sequence[Sequence[float]] | np.ndarray, samples: int | None = None, *, mode: Mode = "linear"
) -> np.ndarray:
    """A path through the given waypoints.

    Args:
        points_xyz: (W, 3) waypoints [m], W >= 2.
        samples: None returns the waypoints themselves; otherwise the number of points M (>= 2)
            to resample the polyline into, first and last waypoint included.
        mode: ``linear`` spreads the samples uniformly in the polyline parameter, i.e. the same
            number per segment whatever its length; ``arclength`` spaces them at equal arc length
            along the whole polyline (the waypoints themselves are then generally not samples).

    Returns:
        (M, 3) positions [m] (a copy).

    Raises:
        InputError: wrong shape, fewer than 2 waypoints, non-finite values, bad ``samples`` or
            ``mode``, or coinciding waypoints with ``arclength``.
    """
    vertices = _as_points(points_xyz, "waypoints")
    mode = _mode(mode)
    if samples is None:
        return vertices.copy()
    m = _count(samples, "samples")
    if mode == "arclength":
        return _arclength_resample(vertices, m)
    return _linear_resample(vertices, m)


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def from_csv(path: str | Path, samples: int | None = None, mode: Mode = "linear") -> np.ndarray:
    """Read a path from a CSV file with columns x, y, z [m].

    The first row may be a header naming the columns (``x,y,z`` in any order, case and spaces
    ignored; extra columns are then allowed and ignored). Without a header every row must be
    exactly three numbers. Blank lines and lines starting with ``#`` are skipped.

    Args:
        path: the CSV file.
        samples: None keeps the file's points; otherwise resample to this many (see :func:`waypoints`).
        mode: ``linear`` or ``arclength`` resampling.

    Returns:
        (M, 3) positions [m].

    Raises:
        InputError: a missing or unreadable file, a malformed row (the message names the file and
            the line), non-finite values or fewer than 2 points.
    """
    path = Path(path)
    mode = _mode(mode)
    if not path.is_file():
        raise InputError(f"{path}: path file not found" + (" (it is a folder)" if path.is_dir() else ""))
    try:
        handle = path.open(newline="", encoding="utf-8-sig")  # utf-8-sig drops a spreadsheet's BOM
    except OSError as err:
        raise InputError(f"{path}: cannot read the path file: {err}") from None
    rows: list[list[float]] = []
    columns: list[int] | None = None  # indices of x, y, z once known
    width = 3  # cells per row
    with handle:
        reader = csv.reader(handle)
        try:
            for cells in reader:
                line = reader.line_num
                cells = [c.strip() for c in cells]
                if not any(cells) or cells[0].startswith("#"):
                    continue
                if columns is None:
                    if not all(_is_number(c) for c in cells):
                        header = [c.lower() for c in cells]
                        missing = [n for n in ("x", "y", "z") if n not in header]
                        if missing:
                            raise InputError(
                                f"{path}, line {line}: expected a header naming columns x, y, z or three numbers, "
                                f"got {','.join(cells)!r}"
                            )
                        columns = [header.index(n) for n in ("x", "y", "z")]
                        width = len(cells)
                        continue
                    columns = [0, 1, 2]
                if len(rows) >= MAX_POINTS:  # a huge file fails here, not in a MemoryError
                    raise InputError(
                        f"{path}, line {line}: more than {MAX_POINTS} points (coopik.paths.MAX_POINTS); "
                        "resample the path to fewer"
                    )
                if len(cells) != width:
                    raise InputError(
                        f"{path}, line {line}: expected {width} values (x, y, z), got {len(cells)}: {','.join(cells)!r}"
                    )
                try:
                    values = [float(cells[i]) for i in columns]
                except ValueError:
                    raise InputError(f"{path}, line {line}: x, y, z must be numbers, got {','.join(cells)!r}") from None
                if not all(math.isfinite(v) for v in values):
                    raise InputError(f"{path}, line {line}: x, y, z must be finite, got {','.join(cells)!r}")
                rows.append(values)
        except csv.Error as err:
            raise InputError(f"{path}, line {reader.line_num}: not valid CSV: {err}") from None
        except UnicodeDecodeError as err:
            raise InputError(f"{path}: not a UTF-8 text file: {err}") from None
    if len(rows) < 2:
        raise InputError(f"{path}: a path needs at least 2 points, the file has {len(rows)}")
    return waypoints(np.array(rows), samples, mode=mode)


def to_csv(path: str | Path, points_xyz: Sequence[Sequence[float]] | np.ndarray, *, header: bool = True) -> Path:
    """Write a path as CSV (``x,y,z`` header, then one point [m] a line) that :func:`from_csv` reads back exactly.

    Args:
        path: the file to write (its folder must exist).
        points_xyz: (M, 3) positions [m].
        header: write the ``x,y,z`` header row.

    Returns:
        The path written.
    """
    arr = _as_points(points_xyz, "points_xyz")
    path = Path(path)
    with path.open("w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        if header:
            writer.writerow(["x", "y", "z"])
        # repr() of a float round-trips exactly, so a saved path reloads bit for bit.
        writer.writerows([[repr(float(v)) for v in row] for row in arr])
    return path
