"""The paper's comparison study, run as independent jobs over processes.

Part 1 tracks every path with every algorithm from the part-1 initial configuration
(Table 2, Figs. 6-12); part 2 repeats SDE ``runs`` times per path from the part-2 initial
configuration, run ``i`` (1-based) with seed ``seed + i - 1`` (Fig. 13). Each job is one
:func:`~coopik.tracking.track_path` written to its own folder::

    out/part1/<algorithm>/<path>/     out/part2/<path>/run_XX/

A folder that already holds a complete run of the same job is kept and skipped, and a
partial one is resumed, so an interrupted study continues where it stopped. When every job
is done, :func:`coopik.report.write_report` writes the tables and figures into ``out`` and
``out/study.json`` records what ran and how long it took.
"""

from __future__ import annotations

import json
import math
import os
import platform
import sys
import time
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import asdict, dataclass
from multiprocessing import get_context
from pathlib import Path
from typing import Sequence

import numpy as np

from .exceptions import CoopikError, InputError, ResultsError

__all__ = [
    "STUDY_PATHS",
    "PART1_ALGORITHMS",
    "PART1_X0",
    "PART2_X0",
    "RELATIVE",
    "PART2_ALGORITHM",
    "StudyJob",
    "study_jobs",
    "job_status",
    "load_study",
    "run_study",
]

STUDY_PATHS: tuple[str, ...] = ("sinusoidal", "circular", "trapezoidal", "rose")
# the paper's four, and the default solver beside them (its own column in Table 2)
PART1_ALGORITHMS: tuple[str, ...] = ("sde", "cfpso", "fpa", "kabc", "hybrid")
PART2_ALGORITHM = "sde"

_H = math.pi / 2
_Q = math.pi / 4
# Reconstruction §5.4 (PROPOSED): the paper's x0 vectors are lost. Layout per robot:
# [x_b, y_b, θ_b, θ1..θ5]; MM2 stands 0.5 m to the -y side so that p2 = p1 + RELATIVE at x0.
PART1_X0: np.ndarray = np.array([0, 0, 0, 0, _H, -_H, _H, 0] + [0, -0.5, 0, 0, _H, -_H, _H, 0], dtype=float)
PART2_X0: np.ndarray = np.array([0, 0, 0, 0, _Q, _Q, _Q, 0] + [0, -0.5, 0, 0, _Q, _Q, _Q, 0], dtype=float)
# p2* - p1* in the world frame [m] (reconstruction §5.3: d = (0, 0.5, 0) with p2* = p1* - d).
RELATIVE: np.ndarray = np.array([[0.0, -0.5, 0.0]])

STUDY_FILE = "study.json"


@dataclass(frozen=True)
class StudyJob:
    """One tracking run of the study: which path, algorithm, seed and start, and where it goes."""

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
        return PART1_X0 if self.part == 1 else PART2_X0


def study_jobs(
    paths: Sequence[str], algorithms: Sequence[str], runs: int, points: int, seed: int, out: Path
) -> list[StudyJob]:
    """The jobs of a study, the slowest first so that two workers finish together.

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


def job_status(job: StudyJob) -> str:
    """What is on disk for ``job``: ``"complete"``, ``"partial"`` (resumable) or ``"missing"``.

    A folder written by a different job (another M, seed, x0, algorithm, path, or with other
    default settings than today's) counts as missing, so it is run again from scratch.
    """
    from .paths import get as get_path
    from .problem import ProblemSettings
    from .solvers import get_solver

    summary = Path(job.folder) / "summary.json"
    if not summary.is_file():
        return "missing"
    solver = get_solver(job.algorithm)
    try:
        s = json.loads(summary.read_text())
        same = (
            s.get("algorithm") == job.algorithm
            and int(s.get("seed", -1)) == job.seed
            and int(s.get("points", -1)) == job.points
            and np.allclose(s.get("x0"), job.x0, rtol=0, atol=1e-12)
            and np.allclose(s.get("relative"), RELATIVE, rtol=0, atol=1e-12)
            and np.allclose(s.get("path"), get_path(job.path)(job.points), rtol=0, atol=1e-12)
            and _plain(s.get("settings")) == _plain(solver.default_settings().to_dict())
            and _plain(s.get("objective")) == _plain(ProblemSettings().resolved(solver.default_tolerance).to_dict())
            and not s.get("warm_start", False)
        )
    except (OSError, ValueError, TypeError, KeyError):
        return "missing"  # unreadable or foreign: written anew
    if not same:
        return "missing"
    if s.get("status") == "complete" and int(s.get("completed", -1)) == job.points:
        return "complete"
    return "partial"


_ROBOT = None


def _robot():
    global _ROBOT
    if _ROBOT is None:
        from .robot import CooperativeRobot

        _ROBOT = CooperativeRobot.youbots()
    return _ROBOT


def _run_job(job: StudyJob) -> dict:
    """Run (or resume) one job in this process; returns what happened, for study.json."""
    status = job_status(job)
    if status == "complete":
        return {"job": job.name, "status": "skipped", "wall_time": 0.0}
    from .paths import get as get_path
    from .tracking import track_path

    start = time.perf_counter()
    result = track_path(_robot(), get_path(job.path)(job.points), RELATIVE, job.x0, job.algorithm, None, job.seed,
                        progress=False, out=job.folder, resume=status == "partial", overwrite=status == "missing")  # fmt: skip
    return {
        "job": job.name,
        "status": "resumed" if status == "partial" else "ran",
        "wall_time": time.perf_counter() - start,
        "solve_time": float(np.sum(result.time)),
        "missed": int((~result.found).sum()),
    }


def _check_inputs(paths, algorithms, runs, points, workers) -> None:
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
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise InputError(f"workers must be an integer >= 1, got {workers!r}")
    if not paths:
        raise InputError("no paths to run")
    if not algorithms and not runs:
        raise InputError("nothing to run: no algorithms for part 1 and runs = 0")


def _bar(total: int, enabled: bool):
    if not enabled:
        return None
    from tqdm.auto import tqdm

    return tqdm(total=total, desc="study", unit="job", dynamic_ncols=True)


def _execute(jobs: list[StudyJob], workers: int, progress: bool) -> tuple[list[dict], list[tuple[StudyJob, str]]]:
    """Run the jobs, in this process (workers = 1) or over a process pool."""
    outcomes: list[dict] = []
    failures: list[tuple[StudyJob, str]] = []
    bar = _bar(len(jobs), progress)

    def done(job: StudyJob, outcome: dict | None, error: BaseException | None) -> None:
        if error is not None:
            failures.append((job, f"{type(error).__name__}: {error}"))
        else:
            outcomes.append(outcome)
        if bar is not None:
            bar.set_postfix_str(job.name, refresh=False)
            bar.update(1)

    try:
        if workers == 1:
            for job in jobs:
                try:
                    done(job, _run_job(job), None)
                except CoopikError as err:
                    done(job, None, err)
        else:
            # spawn, not fork: a forked child would inherit the parent's threads (tqdm's monitor)
            # and locks; each worker builds its robot once and keeps it for all its jobs
            with ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn")) as pool:
                pending: dict[Future, StudyJob] = {pool.submit(_run_job, job): job for job in jobs}
                try:
                    while pending:
                        finished, _ = wait(pending, return_when=FIRST_COMPLETED)
                        for future in finished:
                            job = pending.pop(future)
                            error = future.exception()
                            if error is not None and not isinstance(error, CoopikError):
                                raise error  # a bug, not bad input: the same as with one worker
                            done(job, None if error else future.result(), error)
                except BaseException:
                    pool.shutdown(wait=False, cancel_futures=True)
                    raise
    finally:
        if bar is not None:
            bar.close()
    return outcomes, failures


def load_study(jobs: Sequence[StudyJob]) -> tuple[dict, dict]:
    """The saved results of the study's complete jobs: ``(results[algorithm][path], runs[path])``."""
    from .tracking import TrackingResult

    results: dict[str, dict] = {}
    runs: dict[str, list] = {}
    for job in jobs:
        if job_status(job) != "complete":
            continue
        result = TrackingResult.load(job.folder)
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
) -> int:
    """Run the comparison study, write its tables and figures, and print Table 2 side by side.

    Args:
        paths: path names (default :data:`STUDY_PATHS`).
        algorithms: part-1 algorithms (default :data:`PART1_ALGORITHMS`).
        runs: SDE runs per path in part 2 (0 skips part 2).
        points: points per path M.
        seed: base random seed.
        workers: processes (default ``os.cpu_count()``); 1 runs every job in this process.
        out: the study folder; jobs already complete there are skipped.
        progress: show one progress bar over the jobs.

    Returns:
        0 when every SDE point met the tolerance, 1 when some missed it (listed).

    Raises:
        CoopikError: bad input, or some jobs failed (their errors are listed; the others are kept).
    """
    from .report import part2_table, table2, write_report

    paths = list(paths) if paths else list(STUDY_PATHS)
    algorithms = list(algorithms) if algorithms else list(PART1_ALGORITHMS)
    _check_inputs(paths, algorithms, runs, points, workers)
    workers = workers or os.cpu_count() or 1
    out = Path(out)
    try:  # fail before hours of work, not after
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".coopik-write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as err:
        raise ResultsError(f"cannot write the study folder {out}: {err}") from None
    jobs = study_jobs(paths, algorithms, runs, points, seed, out)
    todo = sum(job_status(j) != "complete" for j in jobs)
    workers = max(1, min(workers, todo)) if todo else 1
    print(f"coopik study: {len(jobs)} jobs ({todo} to run) -> {out} with {workers} worker(s); "
          f"M = {points}, runs = {runs}, seed = {seed}")  # fmt: skip

    started = time.strftime("%Y-%m-%dT%H:%M:%S%z")
    start = time.perf_counter()
    outcomes, failures = _execute(jobs, workers, progress)
    wall = time.perf_counter() - start

    results, part2 = load_study(jobs)
    written = write_report(out, results, part2)
    counts = {s: sum(o["status"] == s for o in outcomes) for s in ("ran", "resumed", "skipped")}
    this = {
        "started": started,
        "wall_time": wall,  # [s] of the jobs (skipped jobs cost nothing), the report not included
        "report_time": time.perf_counter() - start - wall,  # [s]
        "compute_time": float(sum(o.get("wall_time", 0.0) for o in outcomes)),  # [s] summed over the jobs
        "workers": workers,
        "load_average": list(os.getloadavg()) if hasattr(os, "getloadavg") else None,  # other work slows the jobs
    } | counts
    # a re-run that only skips or resumes must not hide how long the study took the first time
    invocations = _previous_invocations(out) + [this]
    record = {
        **this,
        "invocations": invocations,
        "cpu_count": os.cpu_count(),
        "machine": platform.processor() or platform.machine(),
        "python": platform.python_version(),
        "config": {"paths": paths, "algorithms": algorithms, "runs": runs, "points": points, "seed": seed},
        "jobs": [asdict(j) | {"name": j.name} for j in jobs],
        "outcomes": outcomes,
        "failures": [{"job": j.name, "error": e} for j, e in failures],
        "files": [str(p) for p in written],
    }
    (out / STUDY_FILE).write_text(json.dumps(record, indent=2))

    if results:
        print()
        print(table2(results))
    if part2:
        print(f"### Part 2: {runs} {PART2_ALGORITHM.upper()} runs per path from the part-2 x0\n")
        print(part2_table(part2) + "\n")
    print(f"jobs: {counts['ran']} ran, {counts['resumed']} resumed, {counts['skipped']} already complete; "
          f"wall time {wall:.1f} s ({workers} worker(s))")  # fmt: skip
    print(f"tables and figures in {out}: " + ", ".join(p.name for p in written))

    missed = _sde_misses(results, part2)
    if failures:
        listed = "; ".join(f"{j.name}: {e}" for j, e in failures[:10])
        raise CoopikError(f"{len(failures)} of {len(jobs)} study job(s) failed (the others are saved in {out}): {listed}")
    if missed:
        print("SDE points that missed the tolerance: " + "; ".join(missed[:20]) + (" ..." if len(missed) > 20 else ""),
              file=sys.stderr)  # fmt: skip
        return 1
    return 0


def _previous_invocations(out: Path) -> list[dict]:
    try:
        previous = json.loads((out / STUDY_FILE).read_text()).get("invocations", [])
    except (OSError, ValueError, AttributeError):
        return []
    return previous if isinstance(previous, list) else []


def _sde_misses(results: dict, runs: dict) -> list[str]:
    listed = []
    for path, result in results.get("sde", {}).items():
        if result.failed.size:
            listed.append(f"part1 {path}: k = {', '.join(str(int(k)) for k in result.failed[:10])}")
    for path, rs in runs.items():
        for result in rs:
            if result.failed.size:
                listed.append(f"part2 {path} seed {result.seed}: k = {', '.join(str(int(k)) for k in result.failed[:10])}")
    return listed
