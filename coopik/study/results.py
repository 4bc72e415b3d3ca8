"""A study's files on disk: each job's result files stored and checked, ``results.csv``, ``study.json``.

The client writes a worker's files into the job's folder (under the folder's lock,
``summary.json`` last) and loads them back before it counts the job done. ``results.csv``
has one row per complete job; ``study.json`` records what ran, where, and how long it took,
keeping the earlier invocations of the same study folder.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import platform
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from coopik.exceptions import ResultsError
from coopik.study.jobs import Job, StudyJob, job_status

__all__ = [
    "STUDY_FILE",
    "RESULTS_FILE",
    "SUMMARY_FILE",
    "store_files",
    "result_row",
    "write_results_csv",
    "write_study_record",
    "load_study",
    "grouped",
]

STUDY_FILE = "study.json"
RESULTS_FILE = "results.csv"  # one row per job, every study
SUMMARY_FILE = "summary.md"  # a study file's aggregate table


def store_files(folder: Path, files: dict[str, bytes]):
    """Write a job's result files into ``folder`` under its lock (``summary.json`` last), then load them back.

    Returns:
        The folder's :class:`~coopik.run.result.TrackingResult`.

    Raises:
        ResultsError: the folder is locked by another run or cannot be written, or the files
            do not load as one complete, consistent run.
    """
    from coopik.run.checkpoint import fsync_folder as _fsync_folder
    from coopik.run.checkpoint import lock_folder as _lock_folder
    from coopik.run.result import TrackingResult
    from coopik.run.result_files import SUMMARY

    lock = _lock_folder(folder)  # one run writes a results folder at a time
    try:
        order = [n for n in files if n != SUMMARY] + [SUMMARY]  # the summary commits what the CSVs hold
        for name in order:
            tmp = folder / (name + ".tmp")
            with open(tmp, "wb") as f:
                f.write(files[name])
                f.flush()
                os.fsync(f.fileno())
            os.replace(tmp, folder / name)
        _fsync_folder(folder)
    except OSError as err:
        raise ResultsError(f"cannot write the results folder {folder}: {err}", folder=folder) from None
    finally:
        if lock is not None:
            os.close(lock)
    with warnings.catch_warnings(record=True):
        warnings.simplefilter("always")  # a torn file is refused below, with its reason
        result = TrackingResult.load(folder)
    if result.dropped or result.completed != result.n_points:
        why = result.dropped_note or f"{result.completed} of {result.n_points} points"
        raise ResultsError(f"{folder}: the files a worker sent are not a complete run: {why}", folder=folder)
    return result


def result_row(job: Job, result) -> dict:
    """One row of results.csv: the job's keys, then what it gave."""
    k = result.completed
    row = job.row() | {
        "points": result.n_points,
        "completed": k,
        "found": int(result.found.sum()),
        "tolerance": result.tolerance,  # [m]
    }
    row |= {f"rms_{ee}": float(v) for ee, v in zip(result.end_effectors, result.rms)}  # [m]
    row |= {
        "max_error": float(result.errors.max()) if k else math.nan,  # [m], over every end-effector and point
        "motion_mean": float(result.motion.mean()) if k else math.nan,
        "max_step_max": float(result.max_step.max()) if k else math.nan,  # [m or rad]
        "time_mean": float(result.time.mean()) if k else math.nan,  # [s] per point
        "generations_mean": float(result.generations.mean()) if k else math.nan,
        "folder": str(job.folder),
    }
    return row


def write_results_csv(out: Path, rows: list[dict]) -> Path:
    """``results.csv``: one row per job, the union of the rows' columns in order of appearance."""
    columns: list[str] = []
    for row in rows:
        columns += [c for c in row if c not in columns]
    text = io.StringIO()
    writer = csv.DictWriter(text, fieldnames=columns, lineterminator="\n", restval="")
    writer.writeheader()
    for row in rows:
        writer.writerow(
            {
                c: (repr(v) if isinstance(v, float) and math.isfinite(v) else "" if isinstance(v, float) else v)
                for c, v in row.items()
            }
        )
    file = out / RESULTS_FILE
    file.write_text(text.getvalue())
    return file


def write_study_record(
    out: Path,
    this: dict,
    config: dict,
    jobs: Sequence[Job],
    outcomes: list[dict],
    failures: list[tuple[Job, str]],
    written: list[Path],
) -> dict:
    """Write ``study.json``: this invocation (``this``) after the earlier ones, the jobs and what became of them.

    Returns:
        The record written.
    """
    # a re-run that only skips or resumes must not hide how long the study took the first time
    invocations = _previous_invocations(out) + [this]
    try:
        import distributed

        dask_version = distributed.__version__
    except ImportError:  # pragma: no cover - a dependency
        dask_version = None
    record = {
        **this,
        "invocations": invocations,
        "cpu_count": os.cpu_count(),
        "machine": platform.processor() or platform.machine(),
        "python": platform.python_version(),
        "distributed": dask_version,
        "config": config,
        "jobs": [j.record() for j in jobs],
        "outcomes": outcomes,
        "failures": [{"job": j.name, "error": e} for j, e in failures],
        "files": [str(p) for p in written],
    }
    (out / STUDY_FILE).write_text(json.dumps(record, indent=2, default=str))
    return record


def _previous_invocations(out: Path) -> list[dict]:
    try:
        previous = json.loads((out / STUDY_FILE).read_text()).get("invocations", [])
    except (OSError, ValueError, AttributeError):
        return []
    return previous if isinstance(previous, list) else []


def load_study(jobs: Sequence[StudyJob]) -> tuple[dict, dict]:
    """The saved results of the study's complete jobs: ``(results[algorithm][path], runs[path])``."""
    from coopik.run.result import TrackingResult

    return grouped(jobs, {id(j): TrackingResult.load(j.folder) for j in jobs if job_status(j) == "complete"})


def grouped(jobs: Sequence[StudyJob], loaded: dict[int, Any]) -> tuple[dict, dict]:
    """``loaded`` (results by ``id(job)``) as ``(results[algorithm][path], runs[path])``, in the jobs' order."""
    results: dict[str, dict] = {}
    runs: dict[str, list] = {}
    for job in jobs:
        result = loaded.get(id(job))
        if result is None:
            continue
        if job.part == 1:
            results.setdefault(job.algorithm, {})[job.path] = result
        else:
            runs.setdefault(job.path, []).append(result)
    return results, runs
