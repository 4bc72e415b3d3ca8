"""Object poses in CSV files: reading (:func:`from_csv`, three orientation formats) and writing (:func:`to_csv`)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from coopik.exceptions import TaskError, TaskProblem
from coopik.paths.csv_rows import data_rows, is_number, write_rows
from coopik.paths.sampling import MAX_POINTS
from coopik.poses.builders import from_waypoints
from coopik.poses.object_poses import ObjectPoses
from coopik.poses.rotations import rotation_from_quaternion, rpy_rotation, yaw_rotation

__all__ = ["ORIENTATION_COLUMNS", "QUATERNION_NORM_TOLERANCE", "from_csv", "to_csv"]

# The orientation formats a pose file may use, after its x, y, z columns; angles in radians.
ORIENTATION_COLUMNS: dict[str, tuple[str, ...]] = {
    "yaw": ("yaw",),
    "quaternion": ("qx", "qy", "qz", "qw"),
    "rpy": ("roll", "pitch", "yaw"),
}
# How far a quaternion's norm may be from 1 (values rounded for a spreadsheet) before it is refused.
QUATERNION_NORM_TOLERANCE = 1e-3
_MAX_PROBLEMS = 20  # a file wrong on every line reports this many, not thousands
_EXPECTED = "expected columns x, y, z and then yaw, or qx, qy, qz, qw, or roll, pitch, yaw"


def _error(file: str, problems: list[TaskProblem]) -> TaskError:
    """The :class:`TaskError` of ``problems``, worded like the task loader's."""
    if len(problems) == 1:
        field, line, message = problems[0]
        text = file + (f", line {line}" if line is not None else "") + f": {field}: {message}"
    else:
        text = f"{file}: {len(problems)} problems:\n" + "\n".join(
            "  " + (f"line {line}: " if line is not None else "") + f"{field}: {message}"
            for field, line, message in problems
        )
    return TaskError(text, file=file, problems=problems)


def _layout(header: list[str], line: int) -> tuple[str, list[TaskProblem]]:
    """The orientation format a header names, and what is wrong with the header."""
    if all(is_number(c) for c in header):
        return "yaw", [TaskProblem("x", line, f"expected a header row ({_EXPECTED}), got numbers")]
    problems = [
        TaskProblem(name, line, "column given twice") for name in sorted(set(header)) if name and header.count(name) > 1
    ]
    problems += [TaskProblem(name, line, f"missing column ({_EXPECTED})") for name in "xyz" if name not in header]
    has = {name for name in ("qx", "qy", "qz", "qw", "roll", "pitch", "yaw") if name in header}
    quaternion = has & {"qx", "qy", "qz", "qw"}
    angles = has & {"roll", "pitch", "yaw"}
    if quaternion and angles:
        field = sorted(angles)[0]
        problems.append(
            TaskProblem(field, line, "give either qx, qy, qz, qw or angles (yaw, or roll, pitch, yaw), not both")
        )
        return "quaternion", problems
    if quaternion:
        layout = "quaternion"
    elif angles - {"yaw"}:
        layout = "rpy"
    elif angles:
        layout = "yaw"
    else:
        problems.append(TaskProblem("yaw", line, f"no orientation column ({_EXPECTED})"))
        return "yaw", problems
    problems += [
        TaskProblem(name, line, f"missing column (the {layout} format needs {', '.join(ORIENTATION_COLUMNS[layout])})")
        for name in ORIENTATION_COLUMNS[layout]
        if name not in header
    ]
    return layout, problems


def _row(cells: list[str], header: list[str], columns: list[str], line: int) -> tuple[list[float], list[TaskProblem]]:
    """The values of ``columns`` in one data row, and what is wrong with it."""
    if len(cells) != len(header):
        field = header[len(cells)] if len(cells) < len(header) else "row"
        return [], [TaskProblem(field, line, f"expected {len(header)} values ({', '.join(header)}), got {len(cells)}")]
    row: list[float] = []
    problems: list[TaskProblem] = []
    for name in columns:
        text = cells[header.index(name)]
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not math.isfinite(value):
            problems.append(TaskProblem(name, line, f"expected a finite number [{_unit(name)}], got {text!r}"))
        row.append(value)
    if len(columns) == 7 and not problems:  # x, y, z and a quaternion
        norm = math.sqrt(sum(v * v for v in row[3:]))
        if abs(norm - 1.0) > QUATERNION_NORM_TOLERANCE:
            message = f"expected a unit quaternion (norm 1 within {QUATERNION_NORM_TOLERANCE:g}), got norm {norm:.6g}"
            problems.append(TaskProblem("qx,qy,qz,qw", line, message))
    return row, problems


def from_csv(file: str | Path, points: int | None = None) -> ObjectPoses:
    """Read object poses from a CSV file with a header row.

    The header names the columns (any order, case and spaces ignored): ``x, y, z`` [m] and
    one orientation format: ``yaw`` [rad] about the world z axis, or the quaternion
    ``qx, qy, qz, qw`` (normalised; its norm must be 1 within :data:`QUATERNION_NORM_TOLERANCE`),
    or ``roll, pitch, yaw`` [rad] as ``Rz(yaw) Ry(pitch) Rx(roll)``. Other columns are ignored.
    Blank lines and lines starting with ``#`` are skipped. Every problem found (up to 20) is
    reported at once, each with its line and column.

    Args:
        file: the CSV file.
        points: None keeps the file's poses; otherwise this many poses sampled between them
            by arc length (see :func:`coopik.poses.from_waypoints`).

    Returns:
        The poses, one per data row (or ``points`` of them).

    Raises:
        TaskError: a missing or unreadable file, a header without the columns above, a row of
            the wrong length, a value that is not a finite number, a quaternion of the wrong
            norm, or no data row. ``problems`` holds each (column, line, what was expected).
        InputError: resampling refused (``points``, or waypoints that do not move).
    """
    display = str(file)
    header: list[str] | None = None
    layout = "yaw"
    columns: list[str] = []
    rows: list[list[float]] = []
    problems: list[TaskProblem] = []

    def invalid(line: int, message: str) -> None:
        problems.append(TaskProblem("row", line, message))  # the rows end there; those read are still checked

    for line, cells in data_rows(
        Path(file), "pose", lambda message: TaskError(f"{display}: {message}", file=display), invalid
    ):
        if header is None:
            header = [c.lower() for c in cells]
            layout, found = _layout(header, line)
            if found:
                raise _error(display, found)
            columns = ["x", "y", "z", *ORIENTATION_COLUMNS[layout]]
            continue
        if len(rows) >= MAX_POINTS:  # a huge file fails here, not in a MemoryError
            message = f"more than {MAX_POINTS} poses (coopik.paths.MAX_POINTS); sample the file to fewer"
            raise _error(display, [TaskProblem("row", line, message)])
        row, found = _row(cells, header, columns, line)
        problems.extend(found)
        if not found:
            rows.append(row)
        if len(problems) >= _MAX_PROBLEMS:
            break
    if header is None:
        problems.append(TaskProblem("x", None, f"the file is empty ({_EXPECTED} in a header row)"))
    elif not rows and not problems:
        problems.append(TaskProblem("x", None, "no poses after the header"))
    if problems:
        raise _error(display, problems[:_MAX_PROBLEMS])
    data = np.array(rows)
    if layout == "yaw":
        rotations = yaw_rotation(data[:, 3])
    elif layout == "rpy":
        rotations = rpy_rotation(data[:, 3], data[:, 4], data[:, 5])
    else:
        rotations = rotation_from_quaternion(data[:, 3:7])
    if points is None:
        return ObjectPoses(data[:, :3], rotations)
    return from_waypoints(data[:, :3], data[:, 3] if layout == "yaw" else rotations, points)


def _unit(column: str) -> str:
    """The unit of a pose file's column."""
    return "m" if column in ("x", "y", "z") else ("-" if column.startswith("q") else "rad")


def to_csv(file: str | Path, poses: ObjectPoses) -> Path:
    """Write poses as CSV: a header ``x,y,z,qx,qy,qz,qw``, then one pose a line, read back by :func:`from_csv`.

    Args:
        file: the file to write (its folder must exist).
        poses: the poses.

    Returns:
        The path written.
    """
    table = np.hstack([poses.positions, poses.quaternions()])
    return write_rows(Path(file), ["x", "y", "z", "qx", "qy", "qz", "qw"], table)
