"""The files of a results folder: their names, CSV rows with CRC-32 checksums, and reading them back.

Every field of a row is a number or a phase name, so a row is its fields joined by commas.
Every point's row in ``metrics.csv`` ends with two CRC-32 checksums (columns
``trajectory_crc32``, of the point's ``trajectory.csv`` row, and ``crc32``, of the metrics row
itself), so a torn, altered or misplaced row is found: reading keeps the longest consistent
prefix of the points ``summary.json`` counts (k = 0, 1, ... in both files, checksums right) and
says where and why it ends. Rows past the summary's count are an unfinished chunk and are
ignored (see :mod:`coopik.run.checkpoint` for the order of the writes). A run with orientation
targets or collision avoidance has their columns after the positions (:func:`metric_columns`);
a run without them writes the columns it wrote before goals existed. A timed run's
``trajectory.csv`` ends with a column ``t`` [s] (see :mod:`coopik.motion.run_files`), which the
checksums do not cover; it is read past.
"""

from __future__ import annotations

import csv
import io
import json
import zlib
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from coopik._core.phases import PHASES
from coopik.exceptions import ResultsError

__all__ = [
    "TRAJECTORY",
    "METRICS",
    "SUMMARY",
    "RUN_FILES",
    "PLOT_FILES",
    "ANIMATION",
    "CHECKSUMS",
    "TIME_COLUMN",
    "metric_columns",
    "result_columns",
    "header_line",
    "rows_text",
    "read_run",
    "remove_files",
]

TRAJECTORY = "trajectory.csv"
METRICS = "metrics.csv"
SUMMARY = "summary.json"
RUN_FILES = (TRAJECTORY, METRICS, SUMMARY)  # a folder holding any of them holds a run
# what coopik track writes from a run besides it (the plots, the animation): an earlier run's
# copies are removed when a run does not write them again
PLOT_FILES = ("tracking_paths.png", "tracking_errors.png", "tracking_joints.png")
ANIMATION = "animation.html"
CHECKSUMS = ("trajectory_crc32", "crc32")  # the last two columns of metrics.csv
TIME_COLUMN = "t"  # [s] the last column of a timed run's trajectory.csv: when each point is passed


def metric_columns(
    end_effectors: list[str], *, orientation: bool = False, clearance: bool = False, jumps: bool = False
) -> list[str]:
    """The columns of ``metrics.csv`` before its checksums.

    Args:
        end_effectors: the end-effector frames, master first.
        orientation: the run has orientation targets: a column ``orientation_error_<frame>``
            [rad] per end-effector after the positions (``nan`` for a free one).
        clearance: the run has collision avoidance: a column ``clearance`` [m] after them.
        jumps: the run judges continuity: columns ``jump_joint`` (the index in ``trajectory.csv``'s
            joints of the variable that jumps, -1: none) and ``jump_step`` [m or rad] after them.
    """
    cols = ["k", "target_x", "target_y", "target_z"]
    cols += [f"error_{e}" for e in end_effectors]
    cols += [f"{e}_{a}" for e in end_effectors for a in "xyz"]
    if orientation:
        cols += [f"orientation_error_{e}" for e in end_effectors]
    if clearance:
        cols += ["clearance"]
    if jumps:
        cols += ["jump_joint", "jump_step"]
    return cols + ["motion", "max_step", "time", "generations", "evaluations", "found", "in_bounds", "phase"]


def result_columns(result) -> list[str]:
    """The columns of ``metrics.csv`` before its checksums for ``result``: its goals' only if it has them."""
    return metric_columns(
        result.end_effectors,
        orientation=result.orientation_errors is not None,
        clearance=result.clearance is not None,
        jumps=result.jump_joint is not None,
    )


def _relative(saved: Any) -> np.ndarray:
    # (n_ee - 1, 3) for every point (an empty list for one end-effector), or (M, n_ee - 1, 3) per point
    arr = np.array(saved, dtype=float)
    return arr if arr.ndim == 3 else arr.reshape(-1, 3)


def _checksum(fields: list[str]) -> str:
    # Over the fields as csv.reader gives them back, so line endings and a csv rewrite do not matter.
    return _crc(",".join(fields))


def _crc(line: str) -> str:
    return format(zlib.crc32(line.encode()), "08x")


def rows_text(result, start: int, stop: int) -> tuple[str, str]:
    """The lines of points ``start .. stop - 1`` for ``trajectory.csv`` and ``metrics.csv``.

    Every field is a number or a phase name, so no field needs csv quoting and a row is its
    fields joined by commas. Each metrics row ends with the checksum of the point's trajectory
    row and then its own, which pairs the two rows and finds a torn or altered one.
    """
    # one conversion of each array slice to Python numbers: repr of a Python float is the same
    # shortest round-trip text as of a numpy float, at a fraction of the per-element cost
    if stop <= start:
        return "", ""
    part = slice(start, stop)
    x = result.x[part].tolist()
    goals = []  # a run without goals writes exactly the columns it wrote before they existed
    if result.orientation_errors is not None:
        goals.append(result.orientation_errors[part])  # a free end-effector's NaN is written as nan
    if result.clearance is not None:
        goals.append(result.clearance[part, None])
    if result.jump_joint is not None:
        goals.append(np.stack([result.jump_joint[part].astype(float), result.jump_step[part]], axis=1))
    reals = np.concatenate(
        [
            result.path[part],
            result.errors[part],
            result.positions[part].reshape(stop - start, -1),
            *goals,
            np.stack([result.motion[part], result.max_step[part], result.time[part]], axis=1),
        ],
        axis=1,
    ).tolist()
    counts = np.stack(
        [result.generations[part], result.evaluations[part], result.found[part], result.in_bounds[part]], axis=1
    ).astype(np.int64)
    counts = counts.tolist()
    phases = [str(p) for p in result.phase[part]]
    trajectory, metrics = [], []
    for i, k in enumerate(range(start, stop)):
        t = ",".join([str(k), *map(repr, x[i])])
        # the checksums of _checksum(fields), on the lines joined once
        m = ",".join([str(k), *map(repr, reals[i]), *map(str, counts[i]), phases[i], _crc(t)])
        trajectory.append(t + "\n")
        metrics.append(m + "," + _crc(m) + "\n")
    return "".join(trajectory), "".join(metrics)


def header_line(columns: list[str]) -> str:
    """The header line of a CSV file with ``columns``."""
    # csv.writer, not a join: joint names come from the model and may need quoting
    line = io.StringIO()
    csv.writer(line, lineterminator="\n").writerow(columns)
    return line.getvalue()


@dataclass
class _Rows:
    """The header and the first rows of one CSV file, with their line numbers."""

    path: Path
    header: list[str]
    rows: list[tuple[int, list[str]]]  # (line number, fields) of the non-empty rows
    end: str  # why the rows end: where the file ends, or the line it cannot be read past


def _read_rows(path: Path, count: int) -> _Rows:
    # Only the first `count` rows are read: the summary counts the rows that were on disk when
    # it was written, and rows past them are an unfinished chunk of an interrupted run.
    rows: list[tuple[int, list[str]]] = []
    header = None
    try:
        with open(path, newline="") as f:
            reader = csv.reader(f)
            try:
                header = next(reader, None)
                for fields in reader:
                    if len(rows) == count:
                        break
                    if fields:
                        rows.append((reader.line_num, fields))
                end = f"the file ends at line {reader.line_num}"
            except csv.Error as err:  # e.g. a NUL byte
                end = f"line {reader.line_num + 1} is unreadable ({err})"
    except (OSError, UnicodeDecodeError) as err:
        raise ResultsError(f"cannot read {path}: {err}", folder=path.parent) from None
    if not header:
        raise ResultsError(f"{path}: no header row; expected the columns of a coopik results file", folder=path.parent)
    return _Rows(path, header, rows, end)


def _without_times(rows: _Rows, joints: int) -> _Rows:
    """A timed run's trajectory rows without their last column ``t``: the checksums cover the rest."""
    if len(rows.header) != 2 + joints or rows.header[-1] != TIME_COLUMN:
        return rows
    # a torn row stays one value short of the header, so it is still found
    return _Rows(rows.path, rows.header[:-1], [(line, fields[:-1]) for line, fields in rows.rows], rows.end)


def _consistent_prefix(trajectory: _Rows, metrics: _Rows, count: int, checksummed: bool):
    """The parsed rows of points 0, 1, ... up to the first that is missing, torn or out of place.

    Returns:
        ``(x rows, metrics rows, phases, problem)``: ``problem`` says where and why the
        prefix ends (None when all ``count`` points are consistent).
    """
    xs, ms, phases = [], [], []
    numeric = len(metrics.header) - (1 + len(CHECKSUMS) if checksummed else 1)  # the phase (and the checksums) are text
    for i in range(count):
        for rows in (trajectory, metrics):
            if i >= len(rows.rows):
                return xs, ms, phases, f"{rows.path}: no row for point {i} ({rows.end})"
        (t_line, t), (m_line, m) = trajectory.rows[i], metrics.rows[i]
        parsed = []
        # metrics first: its own checksum vouches for the trajectory row's checksum it holds
        for rows, line, fields, stop in ((metrics, m_line, m, numeric), (trajectory, t_line, t, len(t))):
            where = f"{rows.path} line {line} (point {i})"
            if len(fields) != len(rows.header):
                return xs, ms, phases, f"{where}: {len(fields)} values, expected {len(rows.header)} (a torn row)"
            if fields[0] != str(i):
                return xs, ms, phases, f"{where}: k is {fields[0]}, expected {i} (rows out of order, or from two runs)"
            if checksummed and rows is metrics and m[-1] != _checksum(m[:-1]):
                return xs, ms, phases, f"{where}: the row does not match its checksum (a torn or altered row)"
            if checksummed and rows is trajectory and m[-2] != _checksum(t):
                return (
                    xs,
                    ms,
                    phases,
                    f"{where}: the row does not match its checksum in {METRICS} line {m_line} (a torn or altered row)",
                )
            try:
                parsed.append([float(v) for v in fields[1:stop]])
            except ValueError as err:
                return xs, ms, phases, f"{where}: {err}"
        ms.append([float(i)] + parsed[0])
        xs.append(parsed[1])
        phases.append(m[numeric])
    return xs, ms, phases, None


def read_run(folder: Path) -> dict[str, Any]:
    """The run saved in ``folder``, cut at its first inconsistent point.

    Returns:
        The fields of a :class:`~coopik.run.result.TrackingResult`: ``dropped`` counts the points the summary counts but the files do not hold intact, and
        ``dropped_note`` says which row was bad and why.

    Raises:
        ResultsError: ``folder`` holds no summary, or its summary or CSV headers are unreadable.
    """
    if not (folder / SUMMARY).is_file():
        raise ResultsError(f"{folder} is not a coopik results folder (no {SUMMARY})", folder=folder)
    try:
        s = json.loads((folder / SUMMARY).read_text())
        ees = [str(e) for e in s["end_effectors"]]
        joints = [str(j) for j in s["joint_names"]]
        count = int(s["completed"])
        n = len(ees)
        trajectory = _without_times(_read_rows(folder / TRAJECTORY, count), len(joints))
        metrics = _read_rows(folder / METRICS, count)
        if len(trajectory.header) != 1 + len(joints):
            raise ResultsError(
                f"{trajectory.path}: expected a header of {1 + len(joints)} columns (k and the joints)", folder=folder
            )
        # the goals' columns are there when the run had goals: the header says which
        columns = metric_columns(
            ees,
            orientation=f"orientation_error_{ees[0]}" in metrics.header,
            clearance="clearance" in metrics.header,
            jumps="jump_joint" in metrics.header,
        )
        checksummed = metrics.header == columns + list(CHECKSUMS)
        if not checksummed and len(metrics.header) != len(columns):  # without checksums: written before coopik had them
            raise ResultsError(
                f"{metrics.path}: expected a header of {len(columns) + len(CHECKSUMS)} columns: "
                f"{', '.join(columns + list(CHECKSUMS))}",
                folder=folder,
            )
        xs, ms, phases, problem = _consistent_prefix(trajectory, metrics, count, checksummed)
        k = len(xs)
        phase = np.array(phases, dtype="<U7")
        unknown = sorted(set(phase.tolist()) - set(PHASES))
        if unknown:
            raise ResultsError(
                f"{metrics.path}: unknown phase(s) {', '.join(unknown)}; expected one of {', '.join(PHASES)}",
                folder=folder,
            )
        x = np.array(xs, dtype=float).reshape(k, len(joints))
        met = np.array(ms, dtype=float).reshape(k, len(columns) - 1)  # every column but the phase
        c = 4 + n
        g = c + 3 * n  # the first column after the positions: the goals', if any, then the motion
        orientation_errors = clearance = None
        if f"orientation_error_{ees[0]}" in columns:
            orientation_errors, g = met[:, g : g + n], g + n
        if "clearance" in columns:
            clearance, g = met[:, g], g + 1
        jump_joint = jump_step = None
        if "jump_joint" in columns:
            jump_joint, jump_step, g = met[:, g].astype(np.int64), met[:, g + 1], g + 2
        return dict(
            path=np.array(s["path"], dtype=float).reshape(-1, 3),
            relative=_relative(s["relative"]),
            x0=np.array(s["x0"], dtype=float),
            x=x,
            errors=met[:, 4:c],
            positions=met[:, c : c + 3 * n].reshape(k, n, 3),
            motion=met[:, g],
            max_step=met[:, g + 1],
            time=met[:, g + 2],
            generations=met[:, g + 3].astype(int),
            evaluations=met[:, g + 4].astype(int),
            found=met[:, g + 5].astype(bool),
            in_bounds=met[:, g + 6].astype(bool),
            phase=phase,
            joint_names=trajectory.header[1:],
            end_effectors=ees,
            algorithm=str(s["algorithm"]),
            seed=int(s["seed"]),
            settings=dict(s["settings"]),
            objective=dict(s["objective"]),
            model=s.get("model"),
            warm_start=bool(s.get("warm_start", False)),
            model_hash=s.get("model_hash"),
            goals=s.get("goals"),
            orientation_errors=orientation_errors,
            clearance=clearance,
            continuity=s.get("continuity"),
            jump_joint=jump_joint,
            jump_step=jump_step,
            dropped=count - k,
            dropped_note=""
            if problem is None
            else f"{problem}; kept the {k} point(s) before it and dropped {count - k} point(s) that {SUMMARY} counts",
        )
    except ResultsError:
        raise
    except (OSError, json.JSONDecodeError, KeyError, TypeError, ValueError, IndexError) as err:
        raise ResultsError(
            f"{folder / SUMMARY}: not a valid coopik summary ({type(err).__name__}: {err})", folder=folder
        ) from None


def remove_files(folder: str | Path, names: Sequence[str]) -> list[Path]:
    """Remove the files ``names`` that ``folder`` holds (an earlier run's, which no longer describe it): the removed."""
    removed = []
    for name in names:
        path = Path(folder) / name
        if path.is_file():
            path.unlink()
            removed.append(path)
    return removed
