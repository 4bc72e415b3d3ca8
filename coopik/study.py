"""Studies: many independent tracking jobs, run on Dask, saved one folder per job.

Two kinds of study share one engine:

- **the paper's comparison study** (:func:`run_study`). Part 1 tracks every path with every
  algorithm from the part-1 initial configuration (Table 2, Figs. 6-12); part 2 repeats SDE
  ``runs`` times per path from the part-2 initial configuration, run ``i`` (1-based) with seed
  ``seed + i - 1`` (Fig. 13). Jobs are saved to ``out/part1/<algorithm>/<path>/`` and
  ``out/part2/<path>/run_XX/``, and :func:`coopik.report.write_report` writes the tables and
  figures;
- **a study file** (:func:`run_study_file`): a YAML grid of task files x algorithms x seeds x
  solver settings (see :func:`load_study_file`), saved to
  ``out/<task>/<algorithm>/[<settings>/]seed_<s>/``, with one tidy ``results.csv`` (one row per
  job) and a markdown ``summary.md``.

Each job is one :func:`~coopik.tracking.track_path`. Jobs run on Dask's ``distributed``
scheduler: a :class:`distributed.LocalCluster` of one single-threaded worker process per CPU
by default, or any cluster given by its scheduler's address. A worker needs no access to the
client's files: it gets the path, the robot's URDF text, the settings and (for a partial job)
the saved prefix, tracks into a scratch folder of its own and sends the three result files
back; the client writes them into the job's folder (under the folder's lock, ``summary.json``
last) and loads them again to check them (checksums, point count) before it counts the job
done. A worker that dies mid-job loses only that job's unsaved work: the scheduler runs the
job again on another worker, and a job that raises is retried (``retries=``) as well.

A folder that already holds a complete run of the same job is kept and skipped, and a partial
one is resumed (its saved points are sent to the worker, which continues them with the same
per-point seeds, so the numbers equal an uninterrupted run); an interrupted study therefore
continues where it stopped. ``out/study.json`` records what ran, where, and how long it took;
every study also writes ``out/results.csv``.
"""

from __future__ import annotations

import csv
import io
import itertools
import json
import math
import os
import platform
import socket
import sys
import tempfile
import time
import uuid
import warnings
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np

from . import paper
from .exceptions import CoopikError, InputError, ResultsError, SettingsError, TaskError

__all__ = [
    "STUDY_PATHS",
    "PART1_ALGORITHMS",
    "PART2_ALGORITHM",
    "RESULTS_FILE",
    "StudyJob",
    "GridJob",
    "StudyFile",
    "study_jobs",
    "job_status",
    "load_study",
    "load_study_file",
    "study_file_jobs",
    "run_study",
    "run_study_file",
]

STUDY_PATHS: tuple[str, ...] = paper.PATHS
# the paper's four, and the default solver beside them (its own column in Table 2)
PART1_ALGORITHMS: tuple[str, ...] = ("sde", "cfpso", "fpa", "kabc", "hybrid")
PART2_ALGORITHM = "sde"


STUDY_FILE = "study.json"
RESULTS_FILE = "results.csv"  # one row per job, every study
SUMMARY_FILE = "summary.md"  # a study file's aggregate table

RETRIES = 2  # a job that raises (other than a CoopikError, which would only raise again) is run again this often
CONNECT_TIMEOUT = 30.0  # [s] to reach a scheduler given by --scheduler
WORKER_WAIT = 120.0  # [s] for a first worker to join that scheduler


# ---- jobs --------------------------------------------------------------------------------


@dataclass(frozen=True)
class StudyJob:
    """One tracking run of the paper's study: which path, algorithm, seed and start, and where it goes."""

    part: int  # 1 or 2
    algorithm: str
    path: str
    run: int  # 0 in part 1; 1..runs in part 2
    seed: int
    points: int
    folder: str

    @property
    def name(self) -> str:
        """A short label for progress and messages."""
        return f"part{self.part} {self.algorithm}/{self.path}" + (f"/run_{self.run:02d}" if self.part == 2 else "")

    @property
    def x0(self) -> np.ndarray:
        """The initial configuration of the job's part."""
        return paper.PART1_X0 if self.part == 1 else paper.PART2_X0

    def inputs(self) -> dict:
        """What :func:`~coopik.tracking.track_path` gets, as a worker receives it (no file needed)."""
        from .paths import get as get_path

        return {
            "path": get_path(self.path)(self.points),
            "relative": paper.RELATIVE,
            "x0": self.x0,
            "settings": None,
            "objective": None,
            "robot": None,
        }

    def record(self) -> dict:
        """The job as study.json lists it."""
        return asdict(self) | {"name": self.name}

    def row(self) -> dict:
        """The job's key columns in results.csv."""
        return {"part": self.part, "task": self.path, "algorithm": self.algorithm, "run": self.run, "seed": self.seed}


@dataclass(frozen=True, eq=False)
class GridJob:
    """One tracking run of a study file: a task with an algorithm, a seed and settings."""

    task: str  # the task file's name (without .yaml)
    algorithm: str
    seed: int
    swept: tuple[tuple[str, Any], ...]  # the study's settings of this job, (name, value), in the file's order
    points: int
    folder: str
    path: np.ndarray = field(repr=False)  # (M, 3) [m]
    relative: np.ndarray = field(repr=False)
    x0: np.ndarray = field(repr=False)
    settings: Any = field(repr=False)  # the solver's settings object (the task's, with the swept values)
    objective: Any = field(repr=False)  # ProblemSettings (the task's solver.objective)
    robot: dict = field(repr=False)  # _robot_payload(robot): rebuilds the robot in any process
    model_hash: dict = field(repr=False)

    @property
    def label(self) -> str:
        """The swept settings as a folder name, e.g. ``F=0.4,CR=0.7`` (empty without any)."""
        return ",".join(f"{k}={v}" for k, v in self.swept).replace("/", "_").replace(os.sep, "_")

    @property
    def name(self) -> str:
        """A short label for progress and messages."""
        return f"{self.task} {self.algorithm}" + (f" {self.label}" if self.swept else "") + f" seed {self.seed}"

    def inputs(self) -> dict:
        """What :func:`~coopik.tracking.track_path` gets, as a worker receives it (no file needed)."""
        return {
            "path": self.path,
            "relative": self.relative,
            "x0": self.x0,
            "settings": self.settings,
            "objective": self.objective,
            "robot": self.robot,
        }

    def record(self) -> dict:
        """The job as study.json lists it."""
        return {
            "task": self.task,
            "algorithm": self.algorithm,
            "seed": self.seed,
            "settings": dict(self.swept),
            "points": self.points,
            "folder": self.folder,
            "name": self.name,
        }

    def row(self) -> dict:
        """The job's key columns in results.csv."""
        return {"task": self.task, "algorithm": self.algorithm, "seed": self.seed} | dict(self.swept)


Job = StudyJob | GridJob


def study_jobs(
    paths: Sequence[str], algorithms: Sequence[str], runs: int, points: int, seed: int, out: Path
) -> list[StudyJob]:
    """The jobs of the paper's study, the slowest first so that the workers finish together.

    Args:
        paths: path names (:func:`coopik.paths.names`).
        algorithms: part-1 algorithms (:func:`coopik.optimizers.names`).
        runs: SDE runs per path in part 2 (0: no part 2).
        points: points per path M.
        seed: base seed; part 1 uses it for every job, part-2 run ``i`` uses ``seed + i - 1``.
        out: the study folder.

    Returns:
        The jobs, part 1 (the fixed-Gmax baselines first) then part 2.
    """
    # the baselines run to Gmax at almost every point, SDE stops at about a third of it
    cost = {"fpa": 0, "kabc": 1, "cfpso": 2}
    part1 = [
        StudyJob(1, a, p, 0, seed, points, str(out / "part1" / a / p))
        for a in sorted(algorithms, key=lambda a: cost.get(a, 3))
        for p in paths
    ]
    part2 = [
        StudyJob(2, PART2_ALGORITHM, p, i, seed + i - 1, points, str(out / "part2" / p / f"run_{i:02d}"))
        for i in range(1, runs + 1)
        for p in paths
    ]
    return part1 + part2


def _plain(value):
    """JSON round trip, so that tuples and lists (and numpy scalars) compare alike."""
    return json.loads(json.dumps(value, default=float))


def job_status(job: Job) -> str:
    """What is on disk for ``job``: ``"complete"``, ``"partial"`` (resumable) or ``"missing"``.

    A folder written by a different job (another M, seed, x0, path, algorithm, settings or
    objective, or for a study file another robot model) counts as missing, so it is run again
    from scratch.
    """
    from .ik import resolve_objective
    from .solvers import get_solver

    summary = Path(job.folder) / "summary.json"
    if not summary.is_file():
        return "missing"
    solver = get_solver(job.algorithm)
    inputs = job.inputs()
    settings = inputs["settings"] if inputs["settings"] is not None else solver.default_settings()
    objective = resolve_objective(inputs["objective"], solver)
    try:
        s = json.loads(summary.read_text())
        same = (
            s.get("algorithm") == job.algorithm
            and int(s.get("seed", -1)) == job.seed
            and int(s.get("points", -1)) == job.points
            and np.allclose(s.get("x0"), inputs["x0"], rtol=0, atol=1e-12)
            and np.allclose(s.get("relative"), inputs["relative"], rtol=0, atol=1e-12)
            and np.allclose(s.get("path"), inputs["path"], rtol=0, atol=1e-12)
            and _plain(s.get("settings")) == _plain(settings.to_dict())
            and _plain(s.get("objective")) == _plain(objective.to_dict())
            and not s.get("warm_start", False)
            and (not isinstance(job, GridJob) or s.get("model_hash") == job.model_hash)
        )
    except (OSError, ValueError, TypeError, KeyError):
        return "missing"  # unreadable or foreign: written anew
    if not same:
        return "missing"
    if s.get("status") == "complete" and int(s.get("completed", -1)) == job.points:
        return "complete"
    return "partial"


# ---- the worker side ---------------------------------------------------------------------

_ROBOTS: dict = {}  # per process: the robots built so far, by payload key (None: the paper's youBots)


def _robot(payload: dict | None = None):
    """The robot of a job, built once per process and kept for all its jobs."""
    key = None if payload is None else payload["key"]
    robot = _ROBOTS.get(key)
    if robot is None:
        from .robot import CooperativeRobot

        if payload is None:
            robot = CooperativeRobot.youbots()
        else:
            import pinocchio as pin

            from .robot import ModelSource
            from .tracking import model_hash

            # from the URDF text, not the file: a worker need not see the client's files
            source = ModelSource(payload["xml"], payload["origin"], [])
            robot = CooperativeRobot(
                pin.buildModelFromXML(payload["xml"]),
                payload["end_effectors"],
                bounds=payload["bounds"] or None,
                source=source,
            )
            robot.spec = payload["spec"]
            if model_hash(robot) != payload["model_hash"]:
                raise ResultsError(
                    f"the robot built on {socket.gethostname()} from {payload['origin']} differs from "
                    "the client's (its joint bounds or end-effectors); check the coopik and Pinocchio "
                    "versions of the workers"
                )
        _ROBOTS[key] = robot
    return robot


def _robot_payload(robot) -> dict:
    """What a worker needs to rebuild ``robot``: its URDF text, end-effectors, bounds and spec."""
    import hashlib

    from .tracking import model_hash

    if robot.source is None or robot.spec is None:
        raise InputError("a study file's robot must come from a model file or name (it is rebuilt on the workers)")
    payload = {
        "xml": robot.source.xml,
        "origin": robot.source.origin,
        "end_effectors": list(robot.end_effectors),
        "bounds": {k: list(v) for k, v in (robot.spec.get("bounds") or {}).items()},
        "spec": robot.spec,
        "model_hash": model_hash(robot),
    }
    payload["key"] = hashlib.sha256(json.dumps(payload, sort_keys=True, default=str).encode()).hexdigest()
    return payload


def _scratch() -> str | None:
    """The Dask worker's local directory (None outside a worker: the system's temporary folder)."""
    try:
        from distributed import get_worker

        return get_worker().local_directory
    except (ImportError, ValueError):
        return None


def _run_work(work: dict) -> dict:
    """Run one job in this process (a Dask worker) into a scratch folder; returns its result files.

    ``work`` holds everything :func:`~coopik.tracking.track_path` needs (see ``Job.inputs``),
    ``algorithm``, ``seed`` and ``prefix``: the run files of a partial job (or None), which is
    continued. A :class:`CoopikError` is returned, not raised: it would only raise again.
    """
    from .tracking import RUN_FILES, track_path

    start = time.perf_counter()
    where = {"host": socket.gethostname(), "pid": os.getpid()}
    try:
        from distributed import get_worker

        where["worker"] = get_worker().address
    except (ImportError, ValueError):
        where["worker"] = None
    try:
        robot = _robot(work["robot"])
        with tempfile.TemporaryDirectory(prefix="coopik-job-", dir=_scratch()) as tmp:
            folder = Path(tmp) / "run"
            prefix = work["prefix"]
            if prefix:
                folder.mkdir()
                for name, data in prefix.items():
                    (folder / name).write_bytes(data)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # a torn saved row is solved again; the client said so
                track_path(
                    robot,
                    work["path"],
                    work["relative"],
                    work["x0"],
                    work["algorithm"],
                    work["settings"],
                    work["seed"],
                    progress=False,
                    objective=work["objective"],
                    out=folder,
                    resume=bool(prefix),
                )
            files = {name: (folder / name).read_bytes() for name in RUN_FILES}
    except CoopikError as err:
        return where | {"error": f"{type(err).__name__}: {err}"}
    return where | {"files": files, "wall_time": time.perf_counter() - start}


# ---- the client side ---------------------------------------------------------------------


def _store(folder: Path, files: dict[str, bytes]):
    """Write a job's result files into ``folder`` under its lock (``summary.json`` last), then load them back.

    Raises:
        ResultsError: the folder is locked by another run or cannot be written, or the files
            do not load as one complete, consistent run.
    """
    from .tracking import SUMMARY, TrackingResult, _fsync_folder, _lock_folder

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
        raise ResultsError(f"cannot write the results folder {folder}: {err}") from None
    finally:
        if lock is not None:
            os.close(lock)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = TrackingResult.load(folder)
    if result.dropped or result.completed != result.n_points:
        why = result.dropped_note or f"{result.completed} of {result.n_points} points"
        raise ResultsError(f"{folder}: the files a worker sent are not a complete run: {why}")
    del caught
    return result


def _bar(total: int, initial: int, enabled: bool):
    if not enabled:
        return None
    from tqdm.auto import tqdm

    return tqdm(total=total, initial=initial, desc="study", unit="job", dynamic_ncols=True)


def _prefix(job: Job) -> dict[str, bytes] | None:
    from .tracking import RUN_FILES

    folder = Path(job.folder)
    return {name: (folder / name).read_bytes() for name in RUN_FILES if (folder / name).is_file()}


class _Engine:
    """A Dask client on a new LocalCluster (``workers`` processes) or on the scheduler at ``scheduler``."""

    def __init__(self, workers: int, scheduler: str | None):
        import logging

        from distributed import Client, LocalCluster

        self.cluster = self.client = self._config = None
        if scheduler:
            try:
                self.client = Client(scheduler, timeout=CONNECT_TIMEOUT)
            except (OSError, TimeoutError) as err:
                raise InputError(f"cannot reach the Dask scheduler at {scheduler}: {err}") from None
            try:
                self.client.wait_for_workers(1, timeout=WORKER_WAIT)
            except TimeoutError:
                self.client.close()
                raise CoopikError(
                    f"no worker joined the Dask scheduler at {scheduler} within {WORKER_WAIT:.0f} s"
                ) from None
            self.where = scheduler
        else:
            import dask

            # while the cluster lives (its nannies pass the config on to every worker they start):
            # no statistical profiler waking each worker every 10 ms to walk the job's stack
            self._config = dask.config.set({"distributed.worker.profile.enabled": False})
            self._config.__enter__()
            try:
                # one single-threaded process per worker: a job is one long compiled computation; no
                # dashboard, and the scheduler's HTTP endpoints (health, metrics) on a free local port
                self.cluster = LocalCluster(
                    n_workers=workers,
                    threads_per_worker=1,
                    processes=True,
                    dashboard_address=None,
                    scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
                    silence_logs=logging.ERROR,
                )
                self.client = Client(self.cluster)
            except BaseException:
                self.close()
                raise
            self.where = "LocalCluster"
        self.workers = len(self.client.nthreads())

    def close(self) -> None:
        try:
            if getattr(self, "client", None) is not None:
                self.client.close()
        finally:
            try:
                if self.cluster is not None:
                    self.cluster.close()
            finally:
                if getattr(self, "_config", None) is not None:
                    self._config.__exit__(None, None, None)
                    self._config = None


def _execute(
    jobs: list[Job], status: dict[int, str], workers: int, scheduler: str | None, progress: bool
) -> tuple[list[dict], list[tuple[Job, str]], dict, dict]:
    """Run the jobs that are not complete (``status[id(job)]``) on Dask and write each one's folder as it arrives.

    Returns:
        ``(outcomes, failures, engine, stored)``: what happened per job (for study.json), the
        jobs that failed with their errors, where they ran, and the results written, by ``id(job)``.
    """
    outcomes: list[dict] = []
    failures: list[tuple[Job, str]] = []
    stored: dict[int, Any] = {}
    todo = [j for j in jobs if status[id(j)] != "complete"]
    outcomes += [{"job": j.name, "status": "skipped", "wall_time": 0.0} for j in jobs if status[id(j)] == "complete"]
    engine_info = {"scheduler": scheduler or "LocalCluster", "workers": 0}
    if not todo:
        return outcomes, failures, engine_info, stored

    from distributed import as_completed
    from distributed.scheduler import KilledWorker

    bar = engine = None
    try:
        engine = _Engine(workers, scheduler)
        engine_info = {"scheduler": engine.where, "workers": engine.workers}
        bar = _bar(len(jobs), len(jobs) - len(todo), progress)
        token = uuid.uuid4().hex[:8]  # keys unique on a shared scheduler, where another study may run
        futures = {}
        for i, job in enumerate(todo):
            resumed = status[id(job)] == "partial"
            work = job.inputs() | {
                "algorithm": job.algorithm,
                "seed": job.seed,
                "prefix": _prefix(job) if resumed else None,
            }
            key = f"coopik-job-{token}-{i:04d}"
            # earlier jobs first (the slow ones lead); a job that raises is run again, and one whose
            # worker dies is run again by the scheduler (up to distributed.scheduler.allowed-failures)
            future = engine.client.submit(_run_work, work, key=key, retries=RETRIES, priority=len(todo) - i, pure=False)
            futures[future] = (job, key, resumed)
        for future in as_completed(futures):
            job, key, resumed = futures[future]
            if future.status == "error":
                error = future.exception()
                if isinstance(error, KilledWorker):
                    failures.append((job, f"its workers died {error.allowed_failures + 1} times running it"))
                elif isinstance(error, CoopikError):
                    failures.append((job, f"{type(error).__name__}: {error}"))
                else:
                    raise error  # a bug, not bad input: say so at once
            elif future.status == "cancelled":
                failures.append((job, "cancelled by the Dask scheduler"))
            else:
                done = future.result()
                if "error" in done:
                    failures.append((job, done["error"]))
                else:
                    try:
                        result = _store(Path(job.folder), done["files"])
                    except CoopikError as err:
                        failures.append((job, f"{type(err).__name__}: {err}"))
                    else:
                        stored[id(job)] = result
                        outcomes.append(
                            {
                                "job": job.name,
                                "status": "resumed" if resumed else "ran",
                                "wall_time": done["wall_time"],
                                "solve_time": float(np.sum(result.time)),
                                "missed": int((~result.found).sum()),
                                "worker": done["worker"],
                                "host": done["host"],
                                "pid": done["pid"],
                                "key": key,
                            }
                        )
            future.release()
            if bar is not None:
                bar.set_postfix_str(job.name, refresh=False)
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()
        if engine is not None:
            engine.close()
    return outcomes, failures, engine_info, stored


# ---- results.csv -------------------------------------------------------------------------


def _result_row(job: Job, result) -> dict:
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


def _write_results_csv(out: Path, rows: list[dict]) -> Path:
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


# ---- the shared driver -------------------------------------------------------------------


def _check_engine(workers, scheduler) -> None:
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise InputError(f"workers must be an integer >= 1, got {workers!r}")
    if scheduler is not None and (not isinstance(scheduler, str) or not scheduler.strip()):
        raise InputError(f"scheduler must be a Dask scheduler address such as tcp://host:8786, got {scheduler!r}")
    if scheduler is not None and workers is not None:
        raise InputError("workers sizes the LocalCluster, and a scheduler brings its own workers: give one of them")


def _writable(out: Path) -> None:
    try:  # fail before hours of work, not after
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".coopik-write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as err:
        raise ResultsError(f"cannot write the study folder {out}: {err}") from None


def _run_jobs(
    jobs: list[Job],
    out: Path,
    workers: int | None,
    scheduler: str | None,
    progress: bool,
    config: dict,
    header: str,
    report: Callable[[list[Job], dict], tuple[list[Path], list[str], str]],
) -> tuple[dict, list[tuple[Job, str]], list[str]]:
    """Run ``jobs``, then ``report(jobs, results)`` -> (files, misses, text to print); write study.json.

    ``results`` maps ``id(job)`` to the :class:`~coopik.tracking.TrackingResult` of every complete job.
    """
    from .tracking import TrackingResult

    status = {id(j): job_status(j) for j in jobs}
    todo = sum(s != "complete" for s in status.values())
    workers = workers or os.cpu_count() or 1
    workers = max(1, min(workers, todo)) if todo else 1
    engine = scheduler or f"a LocalCluster of {workers} worker process(es)"
    print(f"coopik study: {len(jobs)} jobs ({todo} to run) -> {out} on {engine}; {header}")

    started = time.strftime("%Y-%m-%dT%H:%M:%S%z")
    start = time.perf_counter()
    outcomes, failures, where, stored = _execute(jobs, status, workers, scheduler, progress)
    wall = time.perf_counter() - start

    results = {
        id(j): stored.get(id(j)) or TrackingResult.load(j.folder)
        for j in jobs
        if status[id(j)] == "complete" or id(j) in stored
    }
    rows = [_result_row(j, results[id(j)]) for j in jobs if id(j) in results]
    written, missed, text = report(jobs, results)
    written = [_write_results_csv(out, rows)] + written
    counts = {s: sum(o["status"] == s for o in outcomes) for s in ("ran", "resumed", "skipped")}
    this = {
        "started": started,
        "wall_time": wall,  # [s] of the jobs (skipped jobs cost nothing), the report not included
        "report_time": time.perf_counter() - start - wall,  # [s]
        "compute_time": float(sum(o.get("wall_time", 0.0) for o in outcomes)),  # [s] summed over the jobs
        "workers": where["workers"],
        "scheduler": where["scheduler"],
        "load_average": list(os.getloadavg()) if hasattr(os, "getloadavg") else None,  # other work slows the jobs
    } | counts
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
    if text:
        print()
        print(text)
    print(
        f"jobs: {counts['ran']} ran, {counts['resumed']} resumed, {counts['skipped']} already complete; "
        f"wall time {wall:.1f} s ({where['workers']} worker(s))"
    )
    print(f"tables and figures in {out}: " + ", ".join(p.name for p in written))
    if failures:
        listed = "; ".join(f"{j.name}: {e}" for j, e in failures[:10])
        raise CoopikError(
            f"{len(failures)} of {len(jobs)} study job(s) failed (the others are saved in {out}): {listed}"
        )
    return record, failures, missed


def _previous_invocations(out: Path) -> list[dict]:
    try:
        previous = json.loads((out / STUDY_FILE).read_text()).get("invocations", [])
    except (OSError, ValueError, AttributeError):
        return []
    return previous if isinstance(previous, list) else []


def _print_missed(what: str, missed: list[str]) -> None:
    print(
        f"{what} that missed the tolerance: " + "; ".join(missed[:20]) + (" ..." if len(missed) > 20 else ""),
        file=sys.stderr,
    )


# ---- the paper's study -------------------------------------------------------------------


def _check_inputs(paths, algorithms, runs, points, workers, scheduler=None) -> None:
    from .paths import get as get_path
    from .solvers import get_solver as get

    for p in paths:
        get_path(p)  # unknown names raise InputError listing the valid ones
    for a in list(algorithms) + ([PART2_ALGORITHM] if runs else []):
        get(a)
    if isinstance(runs, bool) or not isinstance(runs, int) or runs < 0:
        raise InputError(f"runs must be an integer >= 0, got {runs!r}")
    if isinstance(points, bool) or not isinstance(points, int) or points < 2:
        raise InputError(f"points must be an integer >= 2, got {points!r}")
    _check_engine(workers, scheduler)
    if not paths:
        raise InputError("no paths to run")
    if not algorithms and not runs:
        raise InputError("nothing to run: no algorithms for part 1 and runs = 0")


def load_study(jobs: Sequence[StudyJob]) -> tuple[dict, dict]:
    """The saved results of the study's complete jobs: ``(results[algorithm][path], runs[path])``."""
    from .tracking import TrackingResult

    return _grouped(jobs, {id(j): TrackingResult.load(j.folder) for j in jobs if job_status(j) == "complete"})


def _grouped(jobs: Sequence[StudyJob], loaded: dict) -> tuple[dict, dict]:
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


def run_study(
    paths: Sequence[str] | None = None,
    algorithms: Sequence[str] | None = None,
    runs: int = 25,
    points: int = 200,
    seed: int = 1,
    workers: int | None = None,
    out: str | Path = Path("results/study"),
    progress: bool = True,
    scheduler: str | None = None,
) -> int:
    """Run the comparison study, write its tables and figures, and print Table 2 side by side.

    Args:
        paths: path names (default :data:`STUDY_PATHS`).
        algorithms: part-1 algorithms (default :data:`PART1_ALGORITHMS`).
        runs: SDE runs per path in part 2 (0 skips part 2).
        points: points per path M.
        seed: base random seed.
        workers: worker processes of the LocalCluster (default ``os.cpu_count()``).
        out: the study folder; jobs already complete there are skipped.
        progress: show one progress bar over the jobs.
        scheduler: the address of a running Dask scheduler (e.g. ``tcp://10.0.0.5:8786``) whose
            workers run the jobs, instead of a LocalCluster.

    Returns:
        0 when every SDE point met the tolerance, 1 when some missed it (listed).

    Raises:
        CoopikError: bad input, or some jobs failed (their errors are listed; the others are kept).
    """
    from .report import part2_table, table2, write_report

    paths = list(paths) if paths else list(STUDY_PATHS)
    algorithms = list(algorithms) if algorithms else list(PART1_ALGORITHMS)
    _check_inputs(paths, algorithms, runs, points, workers, scheduler)
    out = Path(out)
    _writable(out)
    jobs = study_jobs(paths, algorithms, runs, points, seed, out)

    def report(jobs, loaded) -> tuple[list[Path], list[str], str]:
        results, part2 = _grouped(jobs, loaded)
        written = write_report(out, results, part2)
        text = table2(results) if results else ""
        if part2:
            text += (
                ("\n" if text else "") + f"### Part 2: {runs} {PART2_ALGORITHM.upper()} runs per path from the "
                f"part-2 x0\n\n" + part2_table(part2) + "\n"
            )
        return written, _sde_misses(results, part2), text

    config = {"paths": paths, "algorithms": algorithms, "runs": runs, "points": points, "seed": seed}
    _, _, missed = _run_jobs(
        jobs, out, workers, scheduler, progress, config, f"M = {points}, runs = {runs}, seed = {seed}", report
    )
    if missed:
        _print_missed("SDE points", missed)
        return 1
    return 0


def _sde_misses(results: dict, runs: dict) -> list[str]:
    listed = []
    for path, result in results.get("sde", {}).items():
        if result.failed.size:
            listed.append(f"part1 {path}: k = {', '.join(str(int(k)) for k in result.failed[:10])}")
    for path, rs in runs.items():
        for result in rs:
            if result.failed.size:
                listed.append(
                    f"part2 {path} seed {result.seed}: k = {', '.join(str(int(k)) for k in result.failed[:10])}"
                )
    return listed


# ---- study files -------------------------------------------------------------------------
#
#   tasks: [../tasks/circular.yaml]      # task files, relative to this file (at least one)
#   algorithms: [sde]                     # default: each task's solver.algorithm
#   seeds: [1, 2]                         # or {first: 1, count: 25}; default: each task's solver.seed
#   settings: {F: [0.4, 0.5, 0.6], CR: [0.7, 0.9]}   # a list sweeps, a single value is fixed
#   points: 20                            # default: each task's task.path.points
#   output: {dir: ../../results/sweep}    # relative to this file; default results/<file name> beside it


def _study_models():
    """The pydantic schema of a study file (built on first use: pydantic is imported lazily)."""
    global _MODELS
    if _MODELS is not None:
        return _MODELS
    from typing import Annotated

    from pydantic import BaseModel, ConfigDict, Field, StrictInt, StrictStr

    class _Spec(BaseModel):
        # every section forbids unknown keys: a misspelt key fails loudly instead of being ignored
        model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    class StudyOutputSpec(_Spec):
        """The ``output`` section."""

        dir: StrictStr | None = None  # the study folder, relative to the study file

    class StudyFileSpec(_Spec):
        """A study file: a grid of tasks x algorithms x seeds x settings."""

        tasks: Annotated[list[StrictStr], Field(min_length=1)]
        algorithms: Annotated[list[Annotated[StrictStr, Field(min_length=1)]], Field(min_length=1)] | None = None
        # checked after validation, so that errors point at the item's line (a union reports every branch)
        seeds: Any = None
        settings: dict[StrictStr, Any] = {}
        points: Annotated[StrictInt, Field(ge=2)] | None = None
        output: StudyOutputSpec = StudyOutputSpec()

    _MODELS = StudyFileSpec
    return _MODELS


_MODELS = None


@dataclass
class StudyFile:
    """A validated study file (see :func:`load_study_file`); the grid's axes, resolved."""

    source: Path  # the file (absolute)
    display: str  # the file as the user named it, for messages
    tasks: list[Any]  # coopik.task.Task, one per entry of `tasks`
    algorithms: list[str] | None  # None: each task's own
    seeds: list[int] | None  # None: each task's own
    settings: dict[str, list[Any]]  # name -> the values swept (one value: fixed), in the file's order
    points: int | None
    output_dir: Path  # the study folder
    nodes: Any = field(default=None, repr=False)  # the composed YAML, for line numbers

    @property
    def name(self) -> str:
        """The file's name without suffix."""
        return self.source.stem

    def error(self, loc: tuple, message: str) -> TaskError:
        """A :class:`TaskError` naming the file, the line and the dotted field ``loc``."""
        from .task import _line_of, _task_error

        return _task_error(self.display, [(loc, _line_of(self.nodes, loc), message)])


_SCALARS = (bool, int, float, str)


def _describe(error: dict, schema) -> tuple[tuple, str]:
    """A pydantic error as (location in the file, message)."""
    loc = tuple(error["loc"])
    kind = error["type"]
    if kind == "extra_forbidden":
        model = schema
        for elem in loc[:-1]:
            model = model.model_fields[elem].annotation if elem in getattr(model, "model_fields", {}) else None
        allowed = list(getattr(model, "model_fields", {}))
        hint = f"; allowed keys here: {', '.join(allowed)}" if allowed else ""
        return loc, f"unknown key {loc[-1]!r}{hint}"
    if kind == "missing":
        return loc, f"required key {loc[-1]!r} is missing"
    text = repr(error.get("input"))
    text = text if len(text) <= 60 else text[:57] + "..."
    if kind in ("model_type", "model_attributes_type", "dict_type"):
        return loc, f"expected a mapping (key: value), got {text}"
    return loc, f"{error['msg']}, got {text}"


def load_study_file(path: str | Path) -> StudyFile:
    """Read and validate a YAML study file, and load its task files.

    The file's keys: ``tasks`` (task files relative to the study file), ``algorithms``,
    ``seeds`` (a list, or ``{first: S, count: N}``), ``settings`` (solver setting -> a value or
    a list of values to sweep), ``points`` and ``output.dir``. Unknown keys are refused.

    Raises:
        TaskError: the file is missing, not YAML, does not match the schema, or names a task
            file, algorithm or setting that is wrong (each with the file, line and dotted field).
    """
    from pydantic import ValidationError

    from .solvers import get_solver, make_solver_settings
    from .task import _line_of, _task_error, load_task, read_yaml

    path = Path(path)
    display = str(path)
    data, root = read_yaml(path, "study")
    schema = _study_models()
    if not isinstance(data, dict):
        kind = "nothing" if data is None else type(data).__name__
        raise TaskError(
            f"{display}: the top level must be a mapping with the keys {', '.join(schema.model_fields)}, got {kind}"
        )
    try:
        spec = schema.model_validate(data)
    except ValidationError as exc:
        problems = [
            (loc, _line_of(root, loc), message)
            for loc, message in (_describe(e, schema) for e in exc.errors(include_url=False))
        ]
        raise _task_error(display, problems) from None

    folder = path.absolute().parent
    output = folder / Path(spec.output.dir).expanduser() if spec.output.dir else folder / "results" / path.stem
    study = StudyFile(path.absolute(), display, [], None, None, {}, spec.points, output, root)

    # tasks: files relative to this one, each loaded (its errors keep their own file and line)
    names: dict[str, int] = {}
    for i, entry in enumerate(spec.tasks):
        file = folder / Path(entry).expanduser()
        try:
            task = load_task(file)
        except TaskError as err:
            raise study.error(("tasks", i), str(err)) from None
        if task.name in names:
            raise study.error(
                ("tasks", i),
                f"two tasks named {task.name!r} (tasks[{names[task.name]}] too): their "
                "results would share a folder; rename one file",
            )
        names[task.name] = i
        study.tasks.append(task)

    if spec.algorithms is not None:
        for i, algorithm in enumerate(spec.algorithms):
            try:
                get_solver(algorithm)
            except SettingsError as err:
                raise study.error(("algorithms", i), str(err)) from None
            if algorithm in spec.algorithms[:i]:
                raise study.error(("algorithms", i), f"{algorithm!r} is listed twice")
        study.algorithms = list(spec.algorithms)

    study.seeds = _study_seeds(study, spec.seeds)

    for name, values in spec.settings.items():
        values = values if isinstance(values, list) else [values]
        many = isinstance(spec.settings[name], list)
        if not values:
            raise study.error(("settings", name), "give a value, or a list of at least one value to sweep")
        for j, value in enumerate(values):
            loc = ("settings", name, j) if many else ("settings", name)
            if not isinstance(value, _SCALARS):
                raise study.error(loc, f"expected a number, text or true/false, got {value!r}")
            if any(type(v) is type(value) and v == value for v in values[:j]):
                raise study.error(loc, f"{value!r} is listed twice: its jobs would share a folder")
        study.settings[name] = values

    # every setting must exist, and every value be valid, for every algorithm it is combined with
    for task_i, task in enumerate(study.tasks):
        for algorithm in study.algorithms or [task.solver.algorithm]:
            known = [f.name for f in fields(get_solver(algorithm).settings_class)]
            for name, values in study.settings.items():
                if name not in known:
                    raise study.error(
                        ("settings", name),
                        f"{algorithm!r} has no setting {name!r}; its settings: " + ", ".join(k for k in known),
                    )
                for j, value in enumerate(values):
                    try:
                        get_solver(algorithm).check_settings(
                            make_solver_settings(algorithm, **(_task_settings(task, algorithm) | {name: value}))
                        )
                    except (SettingsError, TypeError, ValueError) as err:
                        loc = ("settings", name, j) if isinstance(spec.settings[name], list) else ("settings", name)
                        raise study.error(
                            loc, f"{err} (for {algorithm!r}, with the settings of tasks[{task_i}])"
                        ) from None
    return study


def _study_seeds(study: StudyFile, seeds: Any) -> list[int] | None:
    def integer(value, loc) -> int:
        if isinstance(value, bool) or not isinstance(value, int) or value < 0:
            raise study.error(loc, f"expected an integer >= 0, got {value!r}")
        return value

    if seeds is None:
        return None
    if isinstance(seeds, list):
        if not seeds:
            raise study.error(("seeds",), "give at least one seed")
        out = []
        for i, s in enumerate(seeds):
            s = integer(s, ("seeds", i))
            if s in out:
                raise study.error(("seeds", i), f"seed {s} is listed twice")
            out.append(s)
        return out
    if isinstance(seeds, dict):
        unknown = [k for k in seeds if k not in ("first", "count")]
        if unknown:
            raise study.error(("seeds", unknown[0]), f"unknown key {unknown[0]!r}; allowed keys here: first, count")
        if "count" not in seeds:
            raise study.error(("seeds",), "required key 'count' is missing")
        first = integer(seeds.get("first", 0), ("seeds", "first"))
        count = integer(seeds["count"], ("seeds", "count"))
        if count < 1:
            raise study.error(("seeds", "count"), "expected an integer >= 1, got 0")
        return list(range(first, first + count))
    raise study.error(("seeds",), f"expected a list of seeds or {{first: S, count: N}}, got {seeds!r}")


def _task_settings(task, algorithm: str) -> dict:
    """The task's solver settings that apply to ``algorithm`` (all of them when it is the task's own)."""
    from .solvers import get_solver

    values = dict(task.solver.settings)
    if algorithm != task.solver.algorithm:
        known = [f.name for f in fields(get_solver(algorithm).settings_class)]
        values = {k: v for k, v in values.items() if k in known}
    return values


def study_file_jobs(study: StudyFile, out: Path, points: int | None = None) -> list[GridJob]:
    """The jobs of a study file: tasks x algorithms x settings x seeds, in that order.

    Args:
        study: the loaded file.
        out: the study folder.
        points: points per path, overriding the file's ``points`` and the tasks'.

    Raises:
        TaskError: a task's robot, path or initial configuration is wrong (naming the task file's field).
    """
    from .problem import ProblemSettings
    from .solvers import get_solver, make_solver_settings

    points = points if points is not None else study.points
    names = list(study.settings)
    combos = list(itertools.product(*(study.settings[n] for n in names)))
    jobs: list[GridJob] = []
    for i, written in enumerate(study.tasks):
        task = written.with_overrides(points=points)
        try:
            robot = task.build_robot()
            path = task.path_points()
            relative = task.relative_array(robot)
            x0 = task.initial_x(robot)
            objective = ProblemSettings.from_dict(task.solver.objective)
            payload = _robot_payload(robot)
        except (SettingsError, InputError) as err:
            raise study.error(("tasks", i), f"{task.source}: {err}") from None
        except TaskError as err:
            raise study.error(("tasks", i), str(err)) from None
        for algorithm in study.algorithms or [task.solver.algorithm]:
            for combo in combos:
                swept = tuple(zip(names, combo))
                try:
                    settings = get_solver(algorithm).check_settings(
                        make_solver_settings(algorithm, **(_task_settings(task, algorithm) | dict(swept)))
                    )
                except (SettingsError, TypeError, ValueError) as err:
                    raise study.error(
                        ("settings",), f"{err} (for {algorithm!r} with {dict(swept)}, tasks[{i}])"
                    ) from None
                for seed in study.seeds or [task.solver.seed]:
                    folder = out / task.name / algorithm
                    job = GridJob(
                        task.name,
                        algorithm,
                        seed,
                        swept,
                        path.shape[0],
                        "",
                        path,
                        relative,
                        x0,
                        settings,
                        objective,
                        payload,
                        payload["model_hash"],
                    )
                    folder = folder / job.label if swept else folder
                    jobs.append(_with_folder(job, str(folder / f"seed_{seed}")))
    return jobs


def _with_folder(job: GridJob, folder: str) -> GridJob:
    from dataclasses import replace

    return replace(job, folder=folder)


def _grid_summary(jobs: list[GridJob], results: dict[int, Any], settings: list[str]) -> str:
    """A markdown table: per task, algorithm and settings, aggregated over the seeds."""
    from .report import _md, _num, _sci

    groups: dict[tuple, list] = {}
    for job in jobs:
        groups.setdefault((job.task, job.algorithm, job.swept), []).append(results.get(id(job)))
    header = (
        ["task", "algorithm"]
        + settings
        + ["runs", "points found", "RMS error (mean over runs) [m]", "max error [m]", "motion mean", "time/point [s]"]
    )
    rows = []
    for (task, algorithm, swept), rs in groups.items():
        done = [r for r in rs if r is not None]
        values = dict(swept)
        if done:
            found = sum(int(r.found.sum()) for r in done)
            total = sum(r.n_points for r in done)
            rms = " / ".join(_sci(float(np.mean([r.rms[k] for r in done]))) for k in range(len(done[0].end_effectors)))
            max_error = _sci(max(float(r.errors.max()) for r in done))
            motion = _num(float(np.mean(np.concatenate([r.motion for r in done]))))
            per_point = _num(float(np.mean(np.concatenate([r.time for r in done]))))
            cells = [f"{len(done)}/{len(rs)}", f"{found}/{total}", rms, max_error, motion, per_point]
        else:
            cells = [f"0/{len(rs)}", "–", "–", "–", "–", "–"]
        rows.append([task, algorithm] + [str(values.get(n, "")) for n in settings] + cells)
    return _md(header, rows, ["---", "---"] + ["--:"] * (len(header) - 2))


def run_study_file(
    file: str | Path,
    out: str | Path | None = None,
    points: int | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool = True,
) -> int:
    """Run a study file's grid, write ``results.csv`` and ``summary.md``, and print the summary.

    Args:
        file: the YAML study file (see :func:`load_study_file`).
        out: the study folder (default: the file's ``output.dir``).
        points: points per path, overriding the file and the tasks.
        workers: worker processes of the LocalCluster (default ``os.cpu_count()``).
        scheduler: the address of a running Dask scheduler, instead of a LocalCluster.
        progress: show one progress bar over the jobs.

    Returns:
        0 when every point of every job met its tolerance, 1 when some missed it (listed).

    Raises:
        CoopikError: a bad file or input, or some jobs failed (listed; the others are kept).
    """
    if points is not None and (isinstance(points, bool) or not isinstance(points, int) or points < 2):
        raise InputError(f"points must be an integer >= 2, got {points!r}")
    _check_engine(workers, scheduler)
    study = load_study_file(file)
    out = Path(out) if out is not None else study.output_dir
    jobs = study_file_jobs(study, out, points)
    _writable(out)
    settings = list(study.settings)

    def report(jobs, results) -> tuple[list[Path], list[str], str]:
        text = _grid_summary(jobs, results, settings)
        summary = out / SUMMARY_FILE
        summary.write_text(
            f"# Study {study.name}\n\nFrom `{study.source}`: {len(jobs)} jobs, one row per task, "
            f"algorithm and settings, over the seeds; every job is a row of `{RESULTS_FILE}`.\n\n" + text + "\n"
        )
        missed = [
            f"{j.name}: k = {', '.join(str(int(k)) for k in results[id(j)].failed[:10])}"
            for j in jobs
            if id(j) in results and results[id(j)].failed.size
        ]
        return [summary], missed, text

    config = {
        "file": str(study.source),
        "tasks": [str(t.source) for t in study.tasks],
        "algorithms": study.algorithms,
        "seeds": study.seeds,
        "settings": study.settings,
        "points": points if points is not None else study.points,
    }
    header = f"{len(study.tasks)} task(s)" + (f", settings {', '.join(settings)}" if settings else "")
    _, _, missed = _run_jobs(jobs, out, workers, scheduler, progress, config, header, report)
    if missed:
        _print_missed("jobs with points", missed)
        return 1
    return 0
