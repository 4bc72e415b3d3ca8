"""User paths in CSV files (x, y, z columns [m]): reading, writing, and the ``task.path`` spec."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import StrictStr

from coopik.exceptions import InputError
from coopik.paths import sampling
from coopik.paths.csv_rows import data_rows, is_number, write_rows
from coopik.paths.polyline import waypoints
from coopik.paths.registry import PathSpec, register
from coopik.paths.sampling import Mode
from coopik.paths.schema import Count

__all__ = ["from_csv", "to_csv", "CsvPath"]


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
    mode = sampling.mode(mode)
    rows: list[list[float]] = []
    columns: list[int] | None = None  # indices of x, y, z once known
    width = 3  # cells per row
    for line, cells in data_rows(
        path,
        "path",
        lambda message: InputError(f"{path}: {message}", name="path"),
        lambda line, message: InputError(f"{path}, line {line}: {message}", name="path"),
    ):
        if columns is None:
            if not all(is_number(c) for c in cells):
                header = [c.lower() for c in cells]
                missing = [n for n in ("x", "y", "z") if n not in header]
                if missing:
                    raise InputError(
                        f"{path}, line {line}: expected a header naming columns x, y, z or three numbers, "
                        f"got {','.join(cells)!r}",
                        name="path",
                    )
                columns = [header.index(n) for n in ("x", "y", "z")]
                width = len(cells)
                continue
            columns = [0, 1, 2]
        if len(rows) >= sampling.MAX_POINTS:  # a huge file fails here, not in a MemoryError
            raise InputError(
                f"{path}, line {line}: more than {sampling.MAX_POINTS} points (coopik.paths.MAX_POINTS); "
                "resample the path to fewer",
                name="path",
            )
        if len(cells) != width:
            raise InputError(
                f"{path}, line {line}: expected {width} values (x, y, z), got {len(cells)}: {','.join(cells)!r}",
                name="path",
            )
        try:
            values = [float(cells[i]) for i in columns]
        except ValueError:
            raise InputError(
                f"{path}, line {line}: x, y, z must be numbers, got {','.join(cells)!r}", name="path"
            ) from None
        if not all(math.isfinite(v) for v in values):
            raise InputError(f"{path}, line {line}: x, y, z must be finite, got {','.join(cells)!r}", name="path")
        rows.append(values)
    if len(rows) < 2:
        raise InputError(f"{path}: a path needs at least 2 points, the file has {len(rows)}", name="path")
    return waypoints(np.array(rows), samples, mode=mode)


def to_csv(path: str | Path, points_xyz: Sequence[Sequence[float]] | np.ndarray, *, header: bool = True) -> Path:
    """Write a path as CSV (``x,y,z`` header, then one point [m] a line) that :func:`from_csv` reads back exactly.

    Args:
        path: the file to write (its folder must exist).
        points_xyz: (M, 3) positions [m].
        header: write the ``x,y,z`` header row.

    Returns:
        The path written.

    Raises:
        InputError: ``points_xyz`` is not an (M >= 2, 3) array of finite numbers.
    """
    arr = sampling.as_points(points_xyz, "points_xyz")
    return write_rows(Path(path), ["x", "y", "z"] if header else None, arr)


class CsvPath(PathSpec):
    """``task.path`` of type ``csv``: x, y, z columns [m] read by :func:`from_csv`."""

    error_field = "file"

    type: Literal["csv"]
    file: StrictStr  # relative to the task file
    points: Count | None = None  # M after resampling; None keeps the file's points
    mode: Mode = "linear"

    def generate(self, folder: Path) -> np.ndarray:
        """The file's points (``file`` relative to ``folder``), resampled to ``points`` if given."""
        return from_csv(folder / Path(self.file).expanduser(), self.points, self.mode)


register(CsvPath)
