"""A run's hold on its results folder: the lock, the time-batched checkpoint writer, the resume checks.

- One run writes a folder at a time: a run locks the folder (``flock`` on :data:`LOCK` inside
  it, held until the run ends; the operating system drops it when the process dies, even by a
  crash), and another run that tries is refused at once.
- ``summary.json`` is the commit record: before it is rewritten, both CSV files are flushed to
  disk (``fsync``), so the points it counts are on disk. Each chunk of points is appended to
  both CSV files at once, and the summary is rewritten at most every ``interval`` seconds (and
  at the end, or when interrupted), so an interrupted run keeps what it solved.
- ``summary.json`` records a hash of the robot model (its URDF after xacro, end-effectors and
  bounds), and a run is not resumed with a different model, seed, path, settings or goals
  (orientation targets, collision settings).
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
import time
import warnings
from pathlib import Path
from typing import TYPE_CHECKING, Any
from xml.etree import ElementTree

import numpy as np

from coopik.exceptions import ResultsError, ResultsWarning
from coopik.model.shipped import shipped_name
from coopik.run.result_files import (
    CHECKSUMS,
    METRICS,
    RUN_FILES,
    SUMMARY,
    TRAJECTORY,
    header_line,
    read_run,
    result_columns,
    rows_text,
)

if TYPE_CHECKING:
    from coopik.model.robot import CooperativeRobot
    from coopik.run.result import TrackingResult

__all__ = [
    "LOCK",
    "CHECKPOINT_INTERVAL",
    "ResultWriter",
    "lock_folder",
    "fsync_folder",
    "open_output",
    "model_hash",
    "summary_text",
]

LOCK = ".coopik.lock"  # flock'ed by the run writing the folder; holds its pid
CHECKPOINT_INTERVAL = 0.5  # [s] at most this long between summary.json rewrites (what an interrupt can cost)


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


def lock_folder(folder: Path) -> int | None:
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
        raise ResultsError(f"cannot write the results folder {folder}: {err}", folder=folder) from None
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        holder = os.read(fd, 32).decode(errors="replace").strip() or "unknown"
        os.close(fd)
        raise ResultsError(
            f"{folder} is being written by another run (pid {holder}); wait for it to end or choose another folder",
            folder=folder,
        ) from None
    except OSError as err:  # e.g. a network file system without locks
        os.close(fd)
        raise ResultsError(f"cannot lock the results folder {folder} ({folder / LOCK}): {err}", folder=folder) from None
    os.ftruncate(fd, 0)
    os.write(fd, f"{os.getpid()}\n".encode())
    return fd


class ResultWriter:
    """A run's hold on a results folder: its lock and its two CSV files, open for appending.

    Creating it locks the folder (see :func:`lock_folder`); :meth:`close` (or leaving the
    ``with`` block) releases it. :meth:`start` (re)writes both CSV files with the points the
    result already holds, through a temporary file and a rename, so a torn row of an earlier
    run never survives; :meth:`append` then adds each chunk. A chunk is flushed to the
    operating system at once (it survives the process) and made durable (fsync) only by
    :meth:`write_summary`, at most every ``interval`` seconds, so per-point I/O stays one
    ``write`` per file; :meth:`finish` leaves the summary counting exactly the rows on disk.
    """

    def __init__(self, folder: Path, interval: float = CHECKPOINT_INTERVAL):
        """Lock ``folder`` (see :func:`lock_folder`); ``interval`` [s] is the longest time between checkpoints."""
        self.folder = folder
        self.interval = interval
        self.saved = 0  # the points whose rows are in both files
        self._files: dict[str, object] = {}
        self._last = time.perf_counter()  # when the summary was last written
        self._fixed: dict[str, str] = {}  # the JSON of the run's inputs, the same at every checkpoint
        self._lock = lock_folder(folder)

    def __enter__(self) -> ResultWriter:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def start(self, result: TrackingResult) -> None:
        """Write both CSV files anew with the points of ``result`` and open them for appending."""
        if result.model_hash is None and result._robot is not None:
            result.model_hash = model_hash(result._robot)  # here, not per track_path: only saved runs need it
        trajectory, metrics = rows_text(result, 0, result.completed)
        headers = {
            TRAJECTORY: ["k"] + result.joint_names,
            METRICS: result_columns(result) + list(CHECKSUMS),
        }
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
            for name, rows in ((TRAJECTORY, trajectory), (METRICS, metrics)):
                tmp = self.folder / (name + ".tmp")
                tmp.write_text(header_line(headers[name]) + rows)
                os.replace(tmp, self.folder / name)
                self._files[name] = open(self.folder / name, "a")
        except OSError as err:
            raise ResultsError(f"cannot write the results folder {self.folder}: {err}", folder=self.folder) from None
        self.saved = result.completed

    def append_rows(self, result: TrackingResult, start: int, stop: int) -> None:
        """Append points ``start .. stop - 1`` of ``result`` to both CSV files."""
        try:
            for name, text in zip((TRAJECTORY, METRICS), rows_text(result, start, stop)):
                self._files[name].write(text)
                self._files[name].flush()
        except OSError as err:
            raise ResultsError(
                f"cannot write points {start}..{stop - 1} to {self.folder}: {err}", folder=self.folder
            ) from None
        self.saved = stop

    def append(self, result: TrackingResult, start: int, stop: int, *, final: bool = False) -> None:
        """Append points ``start .. stop - 1``; checkpoint if ``final`` or ``interval`` has passed."""
        self.append_rows(result, start, stop)
        if final or time.perf_counter() - self._last >= self.interval:
            self.write_summary(result)

    def finish(self, result: TrackingResult, done: bool) -> None:
        """Leave the folder consistent and unlock it, whether the run is ``done`` or was cut short.

        ``result`` keeps only the points whose rows are on disk (a chunk's write may have been
        interrupted), and the summary counts them.
        """
        try:
            if result.completed != self.saved or not done:
                result.keep_first(self.saved)
                self.write_summary(result)
        finally:
            self.close()

    def write_summary(self, result: TrackingResult) -> None:
        """Checkpoint: make both CSV files durable, then replace ``summary.json``, which counts their points."""
        tmp = self.folder / (SUMMARY + ".tmp")
        try:
            for f in self._files.values():
                f.flush()
                os.fsync(f.fileno())
            with open(tmp, "w") as f:
                f.write(summary_text(result.summary(inputs=not self._fixed), self._fixed))
                f.flush()
                os.fsync(f.fileno())
            os.replace(tmp, self.folder / SUMMARY)
            fsync_folder(self.folder)
        except OSError as err:
            raise ResultsError(f"cannot write {self.folder / SUMMARY}: {err}", folder=self.folder) from None
        self._last = time.perf_counter()

    def close(self) -> None:
        """Close the CSV files and unlock the folder (idempotent)."""
        for f in self._files.values():
            f.close()
        self._files = {}
        if self._lock is not None:
            os.close(self._lock)
            self._lock = None


# values of summary.json written on one line: indented, a 20,000-point path is 80,000 lines,
# and json's indenting encoder is pure Python (about a second per checkpoint)
_ONE_LINE = (
    "path",
    "x0",
    "relative",
    "goals",
    "points_missing_tolerance",
    "points_outside_bounds",
    "points_too_close",
    "timing",  # a timed run's (coopik.motion.run_files): its per-segment list is as long as the path
)
_INPUTS = ("path", "x0", "relative", "goals")  # what a run is given: the same at every checkpoint


def summary_text(summary: dict, fixed: dict[str, str] | None = None) -> str:
    """``summary`` as JSON, indented, with its long arrays on one line each.

    Args:
        summary: the run's summary (:meth:`~coopik.run.result.TrackingResult.summary`).
        fixed: the JSON text of the run's inputs (path, x0, relative, goals) from an earlier call for
            the same run, reused (``summary`` may then hold None for them); filled in on the
            first call.
    """
    marks = {key: f"@coopik-one-line:{key}@" for key in _ONE_LINE if key in summary}
    text = json.dumps({k: marks.get(k, v) for k, v in summary.items()}, indent=2)
    for key, mark in marks.items():
        if fixed is not None and key in _INPUTS:
            value = fixed.get(key)
            if value is None:
                value = fixed[key] = json.dumps(summary[key])
        else:
            value = json.dumps(summary[key])
        text = text.replace(json.dumps(mark), value, 1)
    return text


def fsync_folder(folder: Path) -> None:
    """Sync ``folder`` itself: the renames into it are durable once it is synced (POSIX)."""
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


def open_output(
    folder: Path, fresh: TrackingResult, *, resume: bool, overwrite: bool, interval: float = CHECKPOINT_INTERVAL
) -> tuple[ResultWriter, TrackingResult]:
    """Lock ``folder`` for a run and set it up.

    Any run file counts as a saved run (a folder whose summary.json was lost still holds
    points), so none is replaced without ``overwrite``. The checks run under the lock, so no
    other run can change the folder between them and the writing.

    Args:
        folder: the results folder.
        fresh: the run about to start, with no point solved.
        resume: continue the run saved in ``folder`` if there is one.
        overwrite: replace the run saved in ``folder``.
        interval: the longest time between checkpoints [s].

    Returns:
        ``(writer, result)``: the writer holding the folder, and the run to continue (the
        saved one when resumed, else ``fresh``).

    Raises:
        ResultsError: ``folder`` is locked by another run, holds a run and neither ``resume``
            nor ``overwrite`` is given, holds a run this one cannot resume, or cannot be written.
    """
    writer = ResultWriter(folder, interval)
    fresh_files = False  # this call writes a new run's files, which hold no point yet
    try:
        present = [name for name in RUN_FILES if (folder / name).exists()]
        if present and not (resume or overwrite):
            raise ResultsError(
                f"{folder} holds a saved run already ({', '.join(present)}); resume it "
                "(resume=True, --resume) or replace it (overwrite=True, --overwrite)",
                folder=folder,
            )
        result = fresh
        if resume and present:
            if SUMMARY not in present:
                raise ResultsError(
                    f"cannot resume {folder}: it holds {', '.join(present)} but no {SUMMARY}, which says "
                    "how many of their points were saved; replace it (overwrite=True, --overwrite)",
                    folder=folder,
                )
            previous = type(fresh)(**read_run(folder))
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
        "robot model": (_named(previous.model), _named(fresh.model)),
        "step limits": ((previous.continuity or {}).get("max_step"), (fresh.continuity or {}).get("max_step")),
    }
    for name, (old, new) in checks.items():
        if old != new:
            raise ResultsError(
                f"cannot resume {folder}: its {name} {old!r} differs from this run's {new!r}", folder=folder
            )
    for name in ("path", "relative", "x0"):
        old, new = getattr(previous, name), getattr(fresh, name)
        if old.shape != new.shape or not np.allclose(old, new, rtol=0, atol=1e-12):
            raise ResultsError(f"cannot resume {folder}: its {name} differs from this run's", folder=folder)
    _same_goals(previous.goals or {}, fresh.goals or {}, folder)


def _same_goals(old: dict, new: dict, folder: Path) -> None:
    """The saved run's orientation targets and collision settings are this run's (``Goals.summary()`` dicts)."""
    for key, name in (("orientation", "orientation targets"), ("collision", "collision settings")):
        if old.get(key) != new.get(key):
            raise ResultsError(
                f"cannot resume {folder}: its {name} {old.get(key)!r} differ from this run's {new.get(key)!r}",
                folder=folder,
            )
    # the same targets in the object's frame point elsewhere when the object turns otherwise
    old_d, new_d = (np.asarray(g.get("directions", []), dtype=float) for g in (old, new))
    if old_d.shape != new_d.shape or not np.allclose(old_d, new_d, rtol=0, atol=1e-12):
        raise ResultsError(
            f"cannot resume {folder}: its orientation targets' world directions differ from this run's", folder=folder
        )


def _named(spec: Any) -> Any:
    """A robot spec with a shipped model's file path given as its name (older runs saved the path)."""
    if isinstance(spec, dict) and isinstance(spec.get("model"), str):
        return {**spec, "model": shipped_name(spec["model"])}
    return spec


def _same_model(previous: TrackingResult, fresh: TrackingResult, folder: Path) -> None:
    old, new = previous.model_hash, fresh.model_hash or model_hash(fresh.robot())
    if not isinstance(old, dict):
        raise ResultsError(
            f"cannot resume {folder}: its {SUMMARY} records no model hash (written by an older coopik), "
            "so a changed robot model would go unnoticed; replace it (overwrite=True, --overwrite)",
            folder=folder,
        )
    changed = [_MODEL_PARTS.get(part, part) for part in sorted(set(old) | set(new)) if old.get(part) != new.get(part)]
    if changed:
        raise ResultsError(
            f"cannot resume {folder}: the robot model changed since the run was saved: "
            f"{' and '.join(changed)} differ; resume with the model it was saved with, or replace "
            "the run (overwrite=True, --overwrite)",
            folder=folder,
        )
