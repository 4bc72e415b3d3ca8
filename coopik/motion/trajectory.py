"""A timed motion (:class:`TimedMotion`) and its file, ``motion.csv``.

``motion.csv`` holds one row per sample: ``t`` [s], then per decision variable its position (the
column named as the variable) [m or rad], its ``<name>.velocity`` [m/s or rad/s] and
``<name>.acceleration`` [m/s^2 or rad/s^2], written with the shortest text that reads back as
the same number. :func:`coopik.retime` makes a motion (:mod:`coopik.motion.timing`).
"""

from __future__ import annotations

import csv
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from coopik.exceptions import ResultsError
from coopik.motion.limits import Limits
from coopik.run.result_files import TIME_COLUMN, header_line

__all__ = ["TimedMotion", "MOTION", "OBJECT_SPEED", "motion_columns", "write_motion", "read_motion", "replace_text"]

MOTION = "motion.csv"
OBJECT_SPEED = "object_speed"  # the name of the master's speed cap among a segment's limiting constraints
_KINDS = ("", ".velocity", ".acceleration")  # the suffixes of a variable's three columns


@dataclass
class TimedMotion:
    """A tracked path in time: samples at ``rate`` and at every solved point, within the limits."""

    t: np.ndarray  # (S,) [s] sample times, from 0 to the duration, every solved point's time among them
    q: np.ndarray  # (S, D) [m or rad] the decision variables x at each sample
    qd: np.ndarray  # (S, D) [m/s or rad/s] their velocities
    qdd: np.ndarray  # (S, D) [m/s^2 or rad/s^2] their accelerations
    joint_names: list[str]  # the D decision variables, in x order
    point_times: np.ndarray | None = None  # (M,) [s] when each solved point is passed (None: read from motion.csv)
    limiting: list[str] | None = None  # (M-1,) per segment: "<joint>.velocity", "<joint>.acceleration", ...
    limits: Limits | None = None  # the velocity and acceleration limits kept
    object_speed: float | None = None  # [m/s] the cap on the master end-effector's speed (None: none)
    rate: float | None = None  # [Hz] the sampling rate
    angular: np.ndarray | None = None  # (D,) bool: the variable is an angle [rad] (else a length [m])

    @property
    def x(self) -> np.ndarray:
        """(S, D) [m or rad] the samples' decision vectors (the same array as :attr:`q`)."""
        return self.q

    @property
    def duration(self) -> float:
        """[s] the time from the first solved point to the last."""
        return float(self.t[-1])

    def summary(self) -> dict:
        """The timing's figures for ``summary.json``: duration, rate, cap, limits, per-segment limiting."""
        names, counts = np.unique(np.array(self.limiting or [], dtype=str), return_counts=True)
        return {
            "duration": self.duration,  # [s]
            "rate": self.rate,  # [Hz]
            "object_speed": self.object_speed,  # [m/s]
            "samples": int(self.t.size),
            "limiting_counts": {str(n): int(c) for n, c in zip(names, counts)},
            "limiting": list(self.limiting or []),
            "limits": None if self.limits is None else self.limits.summary(self.joint_names),
        }

    def write_csv(self, path: str | Path) -> Path:
        """Write ``motion.csv``: ``t`` [s], then per joint its position, ``.velocity`` and ``.acceleration``.

        Each number is written as the shortest text that reads back as the same float.
        """
        return write_motion(self, Path(path))

    @classmethod
    def read_csv(cls, path: str | Path) -> TimedMotion:
        """Read a ``motion.csv`` (its samples and joint names; the limits are in ``summary.json``)."""
        return read_motion(Path(path))


def motion_columns(joint_names: list[str]) -> list[str]:
    """The header of ``motion.csv``: ``t``, then each variable's position, velocity and acceleration."""
    return [TIME_COLUMN] + [name + kind for name in joint_names for kind in _KINDS]


def replace_text(path: Path, text: str) -> None:
    """Write ``text`` as ``path`` through a temporary file and a rename (readers never see half a file)."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def write_motion(motion: TimedMotion, path: Path) -> Path:
    """Write ``motion`` as ``motion.csv`` at ``path`` (through a temporary file and a rename).

    Raises:
        ResultsError: the file cannot be written.
    """
    samples, dof = motion.q.shape
    table = np.empty((samples, 1 + 3 * dof))
    table[:, 0], table[:, 1::3], table[:, 2::3], table[:, 3::3] = motion.t, motion.q, motion.qd, motion.qdd
    # repr: the shortest text that reads back as the same float
    rows = "".join(",".join(map(repr, row)) + "\n" for row in table.tolist())
    try:
        replace_text(path, header_line(motion_columns(list(motion.joint_names))) + rows)
    except OSError as err:
        raise ResultsError(f"cannot write {path}: {err}", folder=path.parent) from None
    return path


def read_motion(path: Path) -> TimedMotion:
    """Read a ``motion.csv`` written by :func:`write_motion` (samples and names; no limits).

    Raises:
        ResultsError: the file is missing, its header is not a motion's, or a row is malformed
            (the message names the line).
    """
    try:
        with open(path, newline="") as f:
            reader = csv.reader(f)
            header = next(reader, [])
            names = header[1::3]
            if len(header) < 4 or (len(header) - 1) % 3 or header != motion_columns(names):
                raise ResultsError(
                    f"{path}: not a motion.csv header (expected t, then <joint>, <joint>.velocity, "
                    "<joint>.acceleration per joint)",
                    folder=path.parent,
                )
            rows = []
            for fields in reader:
                if len(fields) != len(header):
                    raise ResultsError(
                        f"{path} line {reader.line_num}: {len(fields)} values, expected {len(header)}",
                        folder=path.parent,
                    )
                try:
                    rows.append([float(v) for v in fields])
                except ValueError as err:
                    raise ResultsError(f"{path} line {reader.line_num}: {err}", folder=path.parent) from None
    except OSError as err:
        raise ResultsError(f"cannot read {path}: {err}", folder=path.parent) from None
    if not rows:
        raise ResultsError(f"{path}: no samples", folder=path.parent)
    table = np.array(rows)
    return TimedMotion(table[:, 0], table[:, 1::3], table[:, 2::3], table[:, 3::3], names)
