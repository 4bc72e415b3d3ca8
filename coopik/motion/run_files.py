"""A timed run's results folder: ``motion.csv``, the solved points' times in ``trajectory.csv``, the timing summary.

A timed run's folder holds ``motion.csv`` (:mod:`coopik.motion.trajectory`); its ``trajectory.csv``
gains a last column ``t`` [s], the time each solved point is passed (the checksums of
``metrics.csv`` cover the row without it, so the run reads back either way), and its
``summary.json`` a ``timing`` entry (:meth:`TimedMotion.summary`). An untimed run's files are
left exactly as tracking wrote them.
"""

from __future__ import annotations

import csv
import json
import os
from pathlib import Path

import numpy as np

from coopik.exceptions import ResultsError
from coopik.motion.trajectory import MOTION, TimedMotion, replace_text, write_motion
from coopik.run.checkpoint import lock_folder, summary_text
from coopik.run.result_files import SUMMARY, TIME_COLUMN, TRAJECTORY, remove_files

__all__ = ["TIMING_PLOT", "save_timing", "clear_timing"]

TIMING_PLOT = "timing.png"  # coopik.report.timing_plot writes it


def _timed_trajectory(path: Path, times: np.ndarray) -> str:
    """``trajectory.csv``'s text with the column ``t`` [s] after the joints (replaced if it is there)."""
    lines = path.read_text().splitlines()
    header, rows = lines[0], [line for line in lines[1:] if line]
    if len(rows) != times.size:
        raise ResultsError(f"{path}: {len(rows)} solved points, but the motion passes {times.size}", folder=path.parent)
    if next(csv.reader([header]))[-1] == TIME_COLUMN:  # timed before: its times are replaced
        header, rows = header.rsplit(",", 1)[0], [row.rsplit(",", 1)[0] for row in rows]
    return "".join(
        f"{line}\n" for line in [f"{header},{TIME_COLUMN}"] + [f"{r},{t!r}" for r, t in zip(rows, times.tolist())]
    )


def save_timing(folder: str | Path, motion: TimedMotion) -> list[Path]:
    """Write a timed run's files into its results folder (see the module's notes), holding its lock.

    Returns:
        The files written: ``motion.csv``, ``trajectory.csv`` and ``summary.json``.

    Raises:
        ResultsError: another run holds the folder, it holds no run, or a file cannot be written.
    """
    folder = Path(folder)
    if motion.point_times is None:
        raise ResultsError("this motion has no solved points' times (it was read from motion.csv)", folder=folder)
    lock = lock_folder(folder)
    try:
        summary = json.loads((folder / SUMMARY).read_text())
        trajectory = _timed_trajectory(folder / TRAJECTORY, np.asarray(motion.point_times, dtype=float))
        write_motion(motion, folder / MOTION)
        replace_text(folder / TRAJECTORY, trajectory)
        summary["timing"] = motion.summary()
        replace_text(folder / SUMMARY, summary_text(summary))
    except (OSError, json.JSONDecodeError, IndexError) as err:
        raise ResultsError(f"cannot add the timing to {folder}: {err}", folder=folder) from None
    finally:
        if lock is not None:
            os.close(lock)
    return [folder / MOTION, folder / TRAJECTORY, folder / SUMMARY]


def clear_timing(folder: str | Path) -> list[Path]:
    """Remove an earlier timed run's ``motion.csv`` and ``timing.png`` from ``folder``: the files removed."""
    return remove_files(folder, (MOTION, TIMING_PLOT))
