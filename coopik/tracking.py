"""Cooperative path tracking (the paper's Fig. 4) and its results on disk.

For every point k of the master's path, the IK is solved with x_prev = x(k-1) (x0 at the
first point), so the trajectory moves least. The solver gets the points in chunks: one at a
time for the population algorithms, growing runs of points for the compiled local solvers
(``lm``, ``hybrid``), which loop over them without Python. With an output folder, each
chunk is appended to ``trajectory.csv`` and ``metrics.csv`` at once and ``summary.json`` is
rewritten at most every :data:`CHECKPOINT_INTERVAL` seconds (and at the end, or when
interrupted), so an interrupted run keeps what it solved and ``resume=True`` continues it
with the same numbers an uninterrupted run gives (each point has its own seed, drawn from
the run's seed).

A results folder is safe to trust:

- one run writes it at a time: a run locks the folder (``flock`` on :data:`LOCK` inside it,
  held until the run ends; the operating system drops it when the process dies, even by a
  crash), and another run that tries is refused at once;
- ``summary.json`` is the commit record: before it is rewritten, both CSV files are flushed
  to disk (``fsync``), so the points it counts are on disk; rows past its count are an
  unfinished chunk and are ignored;
- every point's row in ``metrics.csv`` ends with two CRC-32 checksums (columns
  ``trajectory_crc32``, of the point's ``trajectory.csv`` row, and ``crc32``, of the metrics
  row itself), so a torn, altered or misplaced row is found. Loading keeps the longest
  consistent prefix of the points the summary counts (k = 0, 1, ... in both files, checksums
  right), warns (:class:`ResultsWarning`) naming the file and line of the first bad row, and
  reports the number of points dropped as ``result.dropped``; ``resume=True`` solves those
  points again;
- ``summary.json`` records a hash of the robot model (its URDF after xacro, end-effectors and
  bounds), and a run is not resumed with a different model.
"""

from __future__ import annotations

import csv
import functools
import hashlib
import io
import json
import os
import platform
import time
import warnings
import zlib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from xml.etree import ElementTree

import numpy as np

from .exceptions import InputError, ResultsError
from .ik import IKSolution, check_reach, resolve_objective, warm_up
from .optimizers import as_seed
from .paths import MAX_POINTS
from .problem import ProblemSettings, relative_array
from .robot import CooperativeRobot
from .solvers import DEFAULT_ALGORITHM, PHASES, SolvedPoints, get_solver

__all__ = ["TrackingResult", "ResultsWarning", "track_path", "load_result", "model_hash", "CHECKPOINT_INTERVAL"]

TRAJECTORY = "trajectory.csv"
METRICS = "metrics.csv"
SUMMARY = "summary.json"
RUN_FILES = (TRAJECTORY, METRICS, SUMMARY)  # a folder holding any of them holds a run
LOCK = ".coopik.lock"  # flock'ed by the run writing the folder; holds its pid
CHECKSUMS = ("trajectory_crc32", "crc32")  # the last two columns of metrics.csv
CHECKPOINT_INTERVAL = 0.5  # [s] at most this long between summary.json rewrites (what an interrupt can cost)
FIRST_CHUNK = 64  # points in the first call of a compiled solver (the calls then grow), so progress shows at once


class ResultsWarning(UserWarning):
    """A results folder was read in part: some saved points were torn or inconsistent and dropped."""


@dataclass
class TrackingResult:
    """A tracked path: per-point configurations and metrics, and how the run was set up."""

    path: np.ndarray  # (M, 3) master end-effector targets p_1*(k) [m]
    relative: np.ndarray  # (n_ee - 1, 3) p_k* - p_1* in the world frame [m]
    x0: np.ndarray  # (D,) initial configuration
    x: np.ndarray  # (K, D) solved configurations, K <= M points done
    errors: np.ndarray  # (K, n_ee) position error per end-effector [m]
    positions: np.ndarray  # (K, n_ee, 3) obtained end-effector positions [m]
    motion: np.ndarray  # (K,) ||x(k) - x(k-1)|| [mixed m and rad]
    max_step: np.ndarray  # (K,) largest single-joint change [m or rad]
    time: np.ndarray  # (K,) solve time per point [s]
    generations: np.ndarray  # (K,) optimizer generations per point
    evaluations: np.ndarray  # (K,) objective evaluations per point
    found: np.ndarray  # (K,) bool, the tolerance was met
    in_bounds: np.ndarray  # (K,) bool, the configuration lies within the bounds
    phase: np.ndarray  # (K,) str, which solver phase gave the point (coopik.solvers.PHASES)
    joint_names: list[str]
    end_effectors: list[str]
    algorithm: str
    seed: int
    settings: dict  # the optimizer's settings
    objective: dict  # the objective's settings (ProblemSettings)
    model: dict | None = None  # CooperativeRobot.spec, to rebuild the robot
    warm_start: bool = False
    model_hash: dict | None = None  # model_hash(robot): what a resumed run must be solved with
    dropped: int = field(default=0, compare=False)  # points the summary counted but the files did not hold intact
    dropped_note: str = field(default="", compare=False)  # which row was bad and why (when dropped > 0)
    _robot: CooperativeRobot | None = field(default=None, repr=False, compare=False)

    @property
    def n_points(self) -> int:
        """M, the number of path points."""
        return int(self.path.shape[0])

    @property
    def completed(self) -> int:
        """K, the number of points solved so far."""
        return int(self.x.shape[0])

    @property
    def targets(self) -> np.ndarray:
        """(M, n_ee, 3) desired positions of every end-effector [m]."""
        return np.concatenate([self.path[:, None, :], self.path[:, None, :] + self.relative[None]], axis=1)

    @property
    def rms(self) -> np.ndarray:
        """(n_ee,) RMS position error over the solved points [m] (the paper's Table 2)."""
        if self.completed == 0:
            return np.full(len(self.end_effectors), np.nan)
        return np.sqrt(np.mean(self.errors**2, axis=0))

    @property
    def tolerance(self) -> float:
        """The position tolerance of the run [m] (as resolved for its solver)."""
        return float(self.objective["tolerance"])

    @property
    def failed(self) -> np.ndarray:
        """Indices (0-based) of the solved points that missed the tolerance."""
        return np.flatnonzero(~self.found)

    def robot(self) -> CooperativeRobot:
        """The robot the path was tracked with (rebuilt from :attr:`model` when loaded)."""
        if self._robot is None:
            if self.model is None:
                raise ResultsError("this result does not record its robot model")
            self._robot = CooperativeRobot.from_spec(self.model)
        return self._robot

    def summary(self) -> dict:
        """The figures of ``summary.json``."""
        import numba
        import pinocchio

        from . import __version__

        k = self.completed
        return {
            "status": "complete" if k == self.n_points else "partial",
            "points": self.n_points,
            "completed": k,
            "algorithm": self.algorithm,
            "seed": self.seed,
            "warm_start": self.warm_start,
            "end_effectors": self.end_effectors,
            "rms_error": dict(zip(self.end_effectors, _floats(self.rms))),  # [m]
            "max_error": dict(zip(self.end_effectors, _floats(self.errors.max(axis=0) if k else self.rms))),  # [m]
            "motion_mean": _float(self.motion.mean()) if k else None,
            "motion_max": _float(self.motion.max()) if k else None,
            "max_step_max": _float(self.max_step.max()) if k else None,  # [m or rad]
            "time_mean": _float(self.time.mean()) if k else None,  # [s]
            "time_median": _float(np.median(self.time)) if k else None,  # [s]
            "time_total": _float(self.time.sum()),  # [s]
            "generations_mean": _float(self.generations.mean()) if k else None,
            "tolerance": self.tolerance,  # [m]
            "points_below_tolerance": int(self.found.sum()),
            "points_missing_tolerance": [int(i) for i in self.failed],
            "points_outside_bounds": [int(i) for i in np.flatnonzero(~self.in_bounds)],
            "phases": {p: int((self.phase == p).sum()) for p in PHASES},  # which phase solved how many points
            "settings": self.settings,
            "objective": self.objective,
            "model": self.model,
            "model_hash": self.model_hash,
            "joint_names": self.joint_names,
            "relative": self.relative.tolist(),
            "x0": self.x0.tolist(),
            "path": self.path.tolist(),
            "versions": {
                "coopik": __version__,
                "pinocchio": pinocchio.__version__,
                "numpy": np.__version__,
                "numba": numba.__version__,
                "python": platform.python_version(),
            },
        }

    def save(self, folder: str | Path) -> Path:
        """Write ``trajectory.csv``, ``metrics.csv`` and ``summary.json`` into ``folder``.

        Raises:
            ResultsError: another run is writing ``folder``, or it cannot be written.
        """
        with _ResultWriter(Path(folder)) as writer:
            writer.start(self)
            writer.write_summary(self)
        return Path(folder)

    @classmethod
    def load(cls, folder: str | Path) -> TrackingResult:
        """Read a results folder written by :meth:`save` or by :func:`track_path` (even a partial one).

        A folder whose rows are torn or inconsistent (see the module's notes) is not refused:
        the points before the first bad row are loaded, with a :class:`ResultsWarning` naming
        its file and line, and ``result.dropped`` counts the points left out.

        Raises:
            ResultsError: ``folder`` holds no run, or its summary or CSV headers are unreadable.
        """
        return load_result(folder)


def _float(v) -> float | None:
    v = float(v)
    return v if np.isfinite(v) else None


def _floats(a) -> list:
    return [_float(v) for v in np.asarray(a).ravel()]


def _trajectory_fields(result: TrackingResult, k: int) -> list[str]:
    return [str(k)] + [repr(float(v)) for v in result.x[k]]


def _metrics_fields(result: TrackingResult, k: int) -> list[str]:
    row = [str(k)] + [repr(float(v)) for v in result.path[k]]
    row += [repr(float(v)) for v in result.errors[k]]
    row += [repr(float(v)) for v in result.positions[k].ravel()]
    row += [repr(float(result.motion[k])), repr(float(result.max_step[k])), repr(float(result.time[k]))]
    row += [
        str(int(result.generations[k])),
        str(int(result.evaluations[k])),
        str(int(result.found[k])),
        str(int(result.in_bounds[k])),
    ]
    return row + [str(result.phase[k])]


def _checksum(fields: list[str]) -> str:
    # Over the fields as csv.reader gives them back, so line endings and a csv rewrite do not matter.
    return format(zlib.crc32(",".join(fields).encode()), "08x")


def _rows_text(result: TrackingResult, start: int, stop: int) -> tuple[str, str]:
    """The lines of points ``start .. stop - 1`` for ``trajectory.csv`` and ``metrics.csv``.

    Every field is a number or a phase name, so no field needs csv quoting and a row is its
    fields joined by commas. Each metrics row ends with the checksum of the point's trajectory
    row and then its own, which pairs the two rows and finds a torn or altered one.
    """
    trajectory, metrics = [], []
    for k in range(start, stop):
        t = _trajectory_fields(result, k)
        m = _metrics_fields(result, k)
        m.append(_checksum(t))
        m.append(_checksum(m))
        trajectory.append(",".join(t) + "\n")
        metrics.append(",".join(m) + "\n")
    return "".join(trajectory), "".join(metrics)


def _header_line(columns: list[str]) -> str:
    # csv.writer, not a join: joint names come from the model and may need quoting
    line = io.StringIO()
    csv.writer(line, lineterminator="\n").writerow(columns)
    return line.getvalue()


@functools.lru_cache(maxsize=16)
def _urdf_digest(xml: str) -> str:
    # Canonical XML without comments or layout: xacro writes its source path into a comment,
    # and a moved checkout or a reformatted file is the same model.
    return hashlib.sha256(
        ElementTree.canonicalize(xml_data=xml, with_comments=False, strip_text=True).encode()
    ).hexdigest()


def model_hash(robot: CooperativeRobot) -> dict[str, str]:
    """SHA-256 digests of what the solver sees of ``robot``, recorded in ``summary.json``.

    Returns:
        ``{"urdf": ..., "end_effectors": ..., "bounds": ...}``: the URDF text after xacro
        (canonical XML, so comments and layout do not count; a robot built from a bare
        Pinocchio model hashes the model's serialisation instead), the end-effector frames in
        order and the decision variables' bounds. A resumed run must match all three.
    """
    if robot.source is not None:
        urdf = _urdf_digest(robot.source.xml)
    else:
        urdf = hashlib.sha256(robot.full_model.saveToString().encode()).hexdigest()
    lower, upper = robot.bounds
    parts = {"end_effectors": list(robot.end_effectors), "bounds": [lower.tolist(), upper.tolist()]}
    digests = {k: hashlib.sha256(json.dumps(v).encode()).hexdigest() for k, v in parts.items()}
    return {"urdf": urdf, **digests}


_MODEL_PARTS = {
    "urdf": "its URDF text (after xacro)",
    "end_effectors": "its end-effectors",
    "bounds": "its joint bounds",
}


def _lock_folder(folder: Path) -> int | None:
    """Lock ``folder`` for this run; the lock file's descriptor (closing it unlocks), or None.

    flock, not a lock file that exists or not: the operating system releases it when the
    process ends however it ends, so a crashed run never leaves a stale lock behind. The
    lock file is never deleted: a run that unlinked it could let two later runs lock two
    different files.
    """
    try:
        import fcntl
    except ImportError:  # no flock (Windows): runs into one folder are not kept apart there
        return None
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd = os.open(folder / LOCK, os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as err:
        raise ResultsError(f"cannot write the results folder {folder}: {err}") from None
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        holder = os.read(fd, 32).decode(errors="replace").strip() or "unknown"
        os.close(fd)
        raise ResultsError(
            f"{folder} is being written by another run (pid {holder}); wait for it to end or choose another folder"
        ) from None
    except OSError as err:  # e.g. a network file system without locks
        os.close(fd)
        raise ResultsError(f"cannot lock the results folder {folder} ({folder / LOCK}): {err}") from None
    os.ftruncate(fd, 0)
    os.write(fd, f"{os.getpid()}\n".encode())
    return fd


class _ResultWriter:
    """A run's hold on a results folder: its lock and its two CSV files, open for appending.

    Creating it locks the folder (see :func:`_lock_folder`); :meth:`close` (or leaving the
    ``with`` block) releases it. :meth:`start` (re)writes both CSV files with the points the
    result already holds, through a temporary file and a rename, so a torn row of an earlier
    run never survives; :meth:`append_rows` then adds each chunk. A chunk is flushed to the
    operating system at once (it survives the process) and made durable (fsync) only by
    :meth:`write_summary`, so per-point I/O stays one ``write`` per file.
    """

    def __init__(self, folder: Path):
        self.folder = folder
        self._files: dict[str, object] = {}
        self._lock = _lock_folder(folder)

    def __enter__(self) -> _ResultWriter:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def start(self, result: TrackingResult) -> None:
        """Write both CSV files anew with the points of ``result`` and open them for appending."""
        if result.model_hash is None and result._robot is not None:
            result.model_hash = model_hash(result._robot)  # here, not per track_path: only saved runs need it
        trajectory, metrics = _rows_text(result, 0, result.completed)
        headers = {
            TRAJECTORY: ["k"] + result.joint_names,
            METRICS: _metric_columns(result.end_effectors) + list(CHECKSUMS),
        }
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
            for name, rows in ((TRAJECTORY, trajectory), (METRICS, metrics)):
                tmp = self.folder / (name + ".tmp")
                tmp.write_text(_header_line(headers[name]) + rows)
                os.replace(tmp, self.folder / name)
                self._files[name] = open(self.folder / name, "a")
        except OSError as err:
            raise ResultsError(f"cannot write the results folder {self.folder}: {err}") from None

    def append_rows(self, result: TrackingResult, start: int, stop: int) -> None:
        """Append points ``start .. stop - 1`` of ``result`` to both CSV files."""
        try:
            for name, text in zip((TRAJECTORY, METRICS), _rows_text(result, start, stop)):
                self._files[name].write(text)
                self._files[name].flush()
        except OSError as err:
            raise ResultsError(f"cannot write points {start}..{stop - 1} to {self.folder}: {err}") from None

    def write_summary(self, result: TrackingResult) -> None:
        """Checkpoint: make both CSV files durable, then replace ``summary.json``, which counts their points."""
        tmp = self.folder / (SUMMARY + ".tmp")
        try:
            for f in self._files.values():
                f.flush()
                os.fsync(f.fileno())
            with open(tmp, "w") as f:
                f.write(json.dumps(result.summary(), indent=2))
                f.flush()
                os.fsync(f.fileno())
            os.replace(tmp, self.folder / SUMMARY)
            _fsync_folder(self.folder)
        except OSError as err:
            raise ResultsError(f"cannot write {self.folder / SUMMARY}: {err}") from None

    def close(self) -> None:
        """Close the CSV files and unlock the folder (idempotent)."""
        for f in self._files.values():
            f.close()
        self._files = {}
        if self._lock is not None:
            os.close(self._lock)
            self._lock = None


def _fsync_folder(folder: Path) -> None:
    # the renames into the folder are durable once the folder itself is synced (POSIX)
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass  # some file systems cannot sync a folder; the files themselves are synced
    finally:
        os.close(fd)


def _metric_columns(end_effectors: list[str]) -> list[str]:
    cols = ["k", "target_x", "target_y", "target_z"]
    cols += [f"error_{e}" for e in end_effectors]
    cols += [f"{e}_{a}" for e in end_effectors for a in "xyz"]
    return cols + ["motion", "max_step", "time", "generations", "evaluations", "found", "in_bounds", "phase"]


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
        raise ResultsError(f"cannot read {path}: {err}") from None
    if not header:
        raise ResultsError(f"{path}: no header row; expected the columns of a coopik results file")
    return _Rows(path, header, rows, end)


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


def _read_folder(folder: Path) -> TrackingResult:
    """The run saved in ``folder``, cut at its first inconsistent point (see :func:`load_result`)."""
    if not (folder / SUMMARY).is_file():
        raise ResultsError(f"{folder} is not a coopik results folder (no {SUMMARY})")
    try:
        s = json.loads((folder / SUMMARY).read_text())
        ees = [str(e) for e in s["end_effectors"]]
        joints = [str(j) for j in s["joint_names"]]
        count = int(s["completed"])
        n = len(ees)
        trajectory = _read_rows(folder / TRAJECTORY, count)
        metrics = _read_rows(folder / METRICS, count)
        if len(trajectory.header) != 1 + len(joints):
            raise ResultsError(f"{trajectory.path}: expected a header of {1 + len(joints)} columns (k and the joints)")
        columns = _metric_columns(ees)
        checksummed = metrics.header == columns + list(CHECKSUMS)
        if not checksummed and len(metrics.header) != len(columns):  # without checksums: written before coopik had them
            raise ResultsError(
                f"{metrics.path}: expected a header of {len(columns) + len(CHECKSUMS)} columns: "
                f"{', '.join(columns + list(CHECKSUMS))}"
            )
        xs, ms, phases, problem = _consistent_prefix(trajectory, metrics, count, checksummed)
        k = len(xs)
        phase = np.array(phases, dtype="<U7")
        unknown = sorted(set(phase.tolist()) - set(PHASES))
        if unknown:
            raise ResultsError(
                f"{metrics.path}: unknown phase(s) {', '.join(unknown)}; expected one of {', '.join(PHASES)}"
            )
        x = np.array(xs, dtype=float).reshape(k, len(joints))
        met = np.array(ms, dtype=float).reshape(k, len(columns) - 1)  # every column but the phase
        c = 4 + n
        return TrackingResult(
            path=np.array(s["path"], dtype=float).reshape(-1, 3),
            relative=np.array(s["relative"], dtype=float).reshape(-1, 3),
            x0=np.array(s["x0"], dtype=float),
            x=x,
            errors=met[:, 4:c],
            positions=met[:, c : c + 3 * n].reshape(k, n, 3),
            motion=met[:, c + 3 * n],
            max_step=met[:, c + 3 * n + 1],
            time=met[:, c + 3 * n + 2],
            generations=met[:, c + 3 * n + 3].astype(int),
            evaluations=met[:, c + 3 * n + 4].astype(int),
            found=met[:, c + 3 * n + 5].astype(bool),
            in_bounds=met[:, c + 3 * n + 6].astype(bool),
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
            dropped=count - k,
            dropped_note=""
            if problem is None
            else f"{problem}; kept the {k} point(s) before it and dropped {count - k} point(s) that {SUMMARY} counts",
        )
    except ResultsError:
        raise
    except (OSError, json.JSONDecodeError, KeyError, TypeError, ValueError, IndexError) as err:
        raise ResultsError(f"{folder / SUMMARY}: not a valid coopik summary ({type(err).__name__}: {err})") from None


def load_result(folder: str | Path) -> TrackingResult:
    """Read a results folder (see :meth:`TrackingResult.load`).

    The points the summary counts are checked row by row (k = 0, 1, ... in both CSV files,
    both checksums right). From the first that fails on, points are dropped, with a
    :class:`ResultsWarning` naming the file and line and why, rather than refusing a folder
    that holds thousands of good points for one torn row; ``result.dropped`` counts them and
    ``result.dropped_note`` repeats the warning.
    """
    result = _read_folder(Path(folder))
    if result.dropped:
        warnings.warn(result.dropped_note, ResultsWarning, stacklevel=2)
    return result


def _empty_result(robot, path, relative, x0, algorithm, seed, settings, objective, warm_start) -> TrackingResult:
    D, n = robot.dof, robot.n_ee
    return TrackingResult(
        path=path,
        relative=relative,
        x0=x0,
        x=np.empty((0, D)),
        errors=np.empty((0, n)),
        positions=np.empty((0, n, 3)),
        motion=np.empty(0),
        max_step=np.empty(0),
        time=np.empty(0),
        generations=np.empty(0, dtype=int),
        evaluations=np.empty(0, dtype=int),
        found=np.empty(0, dtype=bool),
        in_bounds=np.empty(0, dtype=bool),
        phase=np.empty(0, dtype="<U7"),
        joint_names=list(robot.joint_names),
        end_effectors=list(robot.end_effectors),
        algorithm=algorithm,
        seed=seed,
        settings=settings.to_dict(),
        objective=objective.to_dict(),
        model=robot.spec,
        warm_start=warm_start,
        _robot=robot,
    )


def _append(result: TrackingResult, solved: SolvedPoints, positions: np.ndarray, lower, upper) -> None:
    """Add a chunk of solved points."""
    result.x = np.vstack([result.x, solved.x])
    result.errors = np.vstack([result.errors, solved.errors])
    result.positions = np.concatenate([result.positions, positions])
    result.in_bounds = np.append(result.in_bounds, np.all((solved.x >= lower) & (solved.x <= upper), axis=1))
    for name in ("motion", "max_step", "time", "generations", "evaluations", "found", "phase"):
        setattr(result, name, np.append(getattr(result, name), getattr(solved, name)))


def _truncate(result: TrackingResult, count: int) -> None:
    """Keep the first ``count`` points (what the files hold when a chunk's write was interrupted)."""
    for name in (
        "x",
        "errors",
        "positions",
        "motion",
        "max_step",
        "time",
        "generations",
        "evaluations",
        "found",
        "in_bounds",
        "phase",
    ):
        setattr(result, name, getattr(result, name)[:count])


def _open_output(folder: Path, fresh: TrackingResult, *, resume: bool, overwrite: bool):
    """Lock ``folder`` for a run and set it up; ``(writer, result)``, ``result`` being the resumed run if any.

    Any run file counts as a saved run (a folder whose summary.json was lost still holds
    points), so none is replaced without ``overwrite``. The checks run under the lock, so no
    other run can change the folder between them and the writing.
    """
    writer = _ResultWriter(folder)
    fresh_files = False  # this call writes a new run's files, which hold no point yet
    try:
        present = [name for name in RUN_FILES if (folder / name).exists()]
        if present and not (resume or overwrite):
            raise ResultsError(
                f"{folder} holds a saved run already ({', '.join(present)}); resume it "
                "(resume=True, --resume) or replace it (overwrite=True, --overwrite)"
            )
        result = fresh
        if resume and present:
            if SUMMARY not in present:
                raise ResultsError(
                    f"cannot resume {folder}: it holds {', '.join(present)} but no {SUMMARY}, which says "
                    "how many of their points were saved; replace it (overwrite=True, --overwrite)"
                )
            previous = _read_folder(folder)
            _resumable(previous, fresh, folder)
            if previous.dropped:
                warnings.warn(
                    f"resuming {folder}: {previous.dropped_note}; they are solved again", ResultsWarning, stacklevel=3
                )
            previous._robot = fresh._robot
            result = previous
        fresh_files = result is fresh
        writer.start(result)
        writer.write_summary(result)
    except BaseException:
        writer.close()
        if fresh_files:  # interrupted before its first summary: no header-only files may block the next run
            for name in RUN_FILES:
                (folder / name).unlink(missing_ok=True)
        raise
    return writer, result


def _resumable(previous: TrackingResult, fresh: TrackingResult, folder: Path) -> None:
    _same_model(previous, fresh, folder)
    checks = {
        "algorithm": (previous.algorithm, fresh.algorithm),
        "seed": (previous.seed, fresh.seed),
        "settings": (previous.settings, fresh.settings),
        "objective": (previous.objective, fresh.objective),
        "joint names": (previous.joint_names, fresh.joint_names),
        "warm_start": (previous.warm_start, fresh.warm_start),
        "robot model": (previous.model, fresh.model),
    }
    for name, (old, new) in checks.items():
        if old != new:
            raise ResultsError(f"cannot resume {folder}: its {name} {old!r} differs from this run's {new!r}")
    for name in ("path", "relative", "x0"):
        old, new = getattr(previous, name), getattr(fresh, name)
        if old.shape != new.shape or not np.allclose(old, new, rtol=0, atol=1e-12):
            raise ResultsError(f"cannot resume {folder}: its {name} differs from this run's")


def _same_model(previous: TrackingResult, fresh: TrackingResult, folder: Path) -> None:
    old, new = previous.model_hash, fresh.model_hash or model_hash(fresh.robot())
    if not isinstance(old, dict):
        raise ResultsError(
            f"cannot resume {folder}: its {SUMMARY} records no model hash (written by an older coopik), "
            "so a changed robot model would go unnoticed; replace it (overwrite=True, --overwrite)"
        )
    changed = [_MODEL_PARTS.get(part, part) for part in sorted(set(old) | set(new)) if old.get(part) != new.get(part)]
    if changed:
        raise ResultsError(
            f"cannot resume {folder}: the robot model changed since the run was saved: "
            f"{' and '.join(changed)} differ; resume with the model it was saved with, or replace "
            "the run (overwrite=True, --overwrite)"
        )


def track_path(
    robot: CooperativeRobot,
    path: np.ndarray,
    relative: np.ndarray,
    x0: np.ndarray,
    algorithm: str = DEFAULT_ALGORITHM,
    settings=None,
    rng: np.random.Generator | int | None = 0,
    progress: bool = True,
    *,
    objective: ProblemSettings | None = None,
    warm_start: bool = False,
    out: str | Path | None = None,
    resume: bool = False,
    overwrite: bool = False,
    on_point: Callable[[int, IKSolution], None] | None = None,
) -> TrackingResult:
    """Track a master path with the cooperative IK, point by point (paper Fig. 4).

    Args:
        robot: the cooperative robot.
        path: (M, 3) master end-effector targets [m].
        relative: (n_ee - 1, 3) vectors p_k* - p_1* in the world frame [m].
        x0: (D,) initial configuration, within the bounds.
        algorithm: a name from :func:`coopik.algorithms` (default ``hybrid``).
        settings: its settings (its defaults when None).
        rng: seed or Generator; every point gets its own seed drawn from it.
        progress: show a progress bar (points, current error, ETA).
        objective: the tolerance (None: the solver's default) and the paper objective's settings.
        warm_start: seed each point's population with the previous solution (population
            algorithms; an extension of the paper).
        out: results folder, written as the points are solved.
        resume: continue the run saved in ``out`` instead of starting over.
        overwrite: replace a run saved in ``out`` (without it, or ``resume``, a folder that
            holds a run is an error: nothing is lost by accident).
        on_point: ``on_point(k, solution)`` after each solved point (e.g. a live viewer); the
            compiled solvers call it for every point of a chunk once the chunk is solved.

    Returns:
        The tracked path. A point that misses the tolerance is kept and reported in
        ``result.found`` / ``result.failed``; tracking goes on from it. After ``resume``,
        ``result.dropped`` counts the saved points that were torn or inconsistent and were
        solved again (a :class:`ResultsWarning` says which row was bad).

    Raises:
        InputError: a bad path, relative vector or x0, an unreachable target, or both
            ``resume`` and ``overwrite``.
        ResultsError: ``out`` is being written by another run, holds a run and neither
            ``resume`` nor ``overwrite`` is given, or holds a run that this one cannot resume.
    """
    if resume and overwrite:
        raise InputError(
            "resume=True and overwrite=True contradict each other: resume continues the run saved in out, "
            "overwrite replaces it; pass one of them"
        )
    solver = get_solver(algorithm)
    solver.check_robot(robot)
    settings = solver.check_settings(settings)
    objective = resolve_objective(objective, solver)
    try:
        path = np.asarray(path, dtype=float)
    except (TypeError, ValueError):
        raise InputError("path must be numbers of shape (M, 3)") from None
    if path.ndim != 2 or path.shape[1] != 3 or path.shape[0] < 1:
        raise InputError(f"path must have shape (M, 3) with M >= 1, got {path.shape}")
    if path.shape[0] > MAX_POINTS:
        raise InputError(f"path has {path.shape[0]} points; at most {MAX_POINTS} (coopik.paths.MAX_POINTS)")
    if not np.all(np.isfinite(path)):
        bad = int(np.flatnonzero(~np.all(np.isfinite(path), axis=1))[0])
        raise InputError(f"path point {bad} is not finite: {path[bad].tolist()}")
    relative = relative_array(relative, robot.n_ee)
    x0 = robot.check_configuration(x0, "x0")
    reach = robot.reach()
    too_far = np.linalg.norm(np.concatenate([path[:, None], path[:, None] + relative[None]], axis=1), axis=2) > reach
    if too_far.any():  # every target is checked before the first solve, so no run dies midway
        k = int(np.flatnonzero(too_far.any(axis=1))[0])
        try:
            check_reach(robot, np.vstack([path[k], path[k] + relative]))
        except InputError as err:
            raise InputError(f"path point {k}: {err}") from None
    seed = as_seed(rng)
    result = _empty_result(robot, path, relative, x0, algorithm, seed, settings, objective, warm_start)
    writer = None
    if out is not None:
        writer, result = _open_output(Path(out), result, resume=resume, overwrite=overwrite)

    M = path.shape[0]
    seeds = solver.point_seeds(seed, M)
    lower, upper = robot.bounds
    start = saved = result.completed
    # a slightly infeasible solution (strict_bounds off) must not make the next x_prev invalid
    x_prev = np.clip(result.x[-1], lower, upper) if start else x0
    bar, k = None, start
    chunk, checkpoint = (FIRST_CHUNK if solver.batched else 1), time.perf_counter()
    try:  # from here on the folder is locked: every way out must reach the finally that unlocks it
        warm_up(robot, algorithm)  # so the first point's time is solving, not compiling
        bar = _progress(M, start, algorithm, progress)
        while k < M:
            stop = min(M, k + chunk)
            begin = time.perf_counter()
            solved = solver.track(
                robot, path[k:stop], relative, x_prev, objective, settings, seeds[k:stop], warm_start=warm_start
            )
            if solver.batched and time.perf_counter() - begin < 0.25 * CHECKPOINT_INTERVAL:
                chunk *= 2  # compiled solvers: fewer, longer calls, so per-call costs stay small
            positions = solved.positions if solved.positions is not None else robot.positions(solved.x)
            _append(result, solved, positions, lower, upper)
            if writer is not None:
                writer.append_rows(result, k, stop)
                saved = stop
                if time.perf_counter() - checkpoint >= CHECKPOINT_INTERVAL or stop == M:
                    writer.write_summary(result)
                    checkpoint = time.perf_counter()
            if on_point is not None:
                for i in range(k, stop):
                    on_point(i, _solution(result, i))
            if bar is not None:
                bar.set_postfix(err=f"{solved.errors[-1].max():.1e}", missed=int((~result.found).sum()), refresh=False)
                bar.update(stop - k)
            x_prev = np.clip(solved.x[-1], lower, upper)
            k = stop
    finally:
        if bar is not None:
            bar.close()
        if writer is not None:
            try:
                if result.completed != saved or k < M:
                    _truncate(result, saved)  # the files hold exactly what the summary will say
                    writer.write_summary(result)
            finally:
                writer.close()
    return result


def _solution(result: TrackingResult, k: int) -> IKSolution:
    """Point ``k`` of a result as an :class:`IKSolution` (for ``on_point`` callbacks)."""
    return IKSolution(
        x=result.x[k],
        errors=result.errors[k],
        motion=float(result.motion[k]),
        max_step=float(result.max_step[k]),
        found=bool(result.found[k]),
        in_bounds=bool(result.in_bounds[k]),
        fun=float("nan"),
        generations=int(result.generations[k]),
        evaluations=int(result.evaluations[k]),
        time=float(result.time[k]),
        phase=str(result.phase[k]),
    )


def _progress(total: int, initial: int, algorithm: str, enabled: bool):
    if not enabled:
        return None
    from tqdm.auto import tqdm

    # disable=None: no bar when stderr is not a terminal (logs, pipes)
    return tqdm(
        total=total, initial=initial, desc=f"tracking ({algorithm})", unit="pt", dynamic_ncols=True, disable=None
    )
