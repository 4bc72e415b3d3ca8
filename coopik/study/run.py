"""Running a study: check the inputs, build the plan of jobs, run it on Dask, then write the report.

:func:`plan_study` and :func:`plan_study_file` check everything and build the jobs before any
work (a bad input raises, and nothing is written); :func:`run_plan` runs the jobs that are not
complete yet, writes the report, ``results.csv`` and ``study.json``, and returns a
:class:`StudyResult`. :func:`run_study` and :func:`run_study_file` do both. Nothing here
prints: only the progress bar (on stderr) shows while the jobs run.
"""

from __future__ import annotations

import functools
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from coopik.exceptions import CoopikError, InputError, ResultsError
from coopik.study.engine import check_engine, execute
from coopik.study.jobs import (
    PART1_ALGORITHMS,
    PART2_ALGORITHM,
    STUDY_PATHS,
    Job,
    job_status,
    study_jobs,
    too_many_jobs,
)
from coopik.study.reports import Report, grid_report, paper_report
from coopik.study.results import result_row, write_results_csv, write_study_record
from coopik.study.study_file import load_study_file, study_file_jobs

__all__ = ["StudyPlan", "StudyResult", "plan_study", "plan_study_file", "run_plan", "run_study", "run_study_file"]


@dataclass(frozen=True)
class StudyPlan:
    """A checked study, its jobs built and their state on disk read: what :func:`run_plan` runs."""

    out: Path  # the study folder (it exists and can be written)
    jobs: list[Job]
    status: dict[int, str]  # job_status of each job, by id(job), read when the plan was made
    workers: int  # worker processes of the LocalCluster (at most one per job to run); unused with a scheduler
    scheduler: str | None  # the address of a running Dask scheduler, instead of a LocalCluster
    progress: bool  # one progress bar over the jobs, on stderr
    config: dict  # the study's parameters, as study.json records them
    report: Callable[[list[Job], dict[int, Any]], Report] = field(repr=False)  # writes the report of the results

    @property
    def todo(self) -> int:
        """The jobs to run (or resume): those not complete in :attr:`out`."""
        return sum(s != "complete" for s in self.status.values())


@dataclass(frozen=True)
class StudyResult:
    """What a study did: its jobs' fate, the rows of ``results.csv``, the report's files and tables."""

    out: Path  # the study folder
    jobs: int  # jobs in the study
    ran: int  # jobs run from scratch
    resumed: int  # partial jobs continued
    skipped: int  # jobs already complete in `out`
    failures: list[tuple[str, str]]  # (job name, error) of each job that failed; the others are saved
    rows: list[dict]  # results.csv: one row per complete job
    files: list[Path]  # written: results.csv, then the report's files (study.json beside them)
    table: str  # markdown: Table 2 and the part-2 table, or a study file's summary (may be empty)
    missed: list[str]  # the jobs with points that missed the tolerance, "<job>: k = 3, 17"
    wall_time: float  # [s] of the jobs (skipped jobs cost nothing), the report not included
    workers: int  # Dask workers that ran the jobs (0 when nothing ran)
    scheduler: str  # "LocalCluster" or the scheduler's address

    @property
    def done(self) -> int:
        """The jobs complete after this run."""
        return self.ran + self.resumed + self.skipped

    def raise_for_failures(self) -> None:
        """Raise if some jobs failed.

        Raises:
            CoopikError: listing the first ten failed jobs with their errors.
        """
        if self.failures:
            listed = "; ".join(f"{name}: {error}" for name, error in self.failures[:10])
            raise CoopikError(
                f"{len(self.failures)} of {self.jobs} study job(s) failed (the others are saved in {self.out}): "
                f"{listed}"
            )


def _writable(out: Path) -> None:
    try:  # fail before hours of work, not after
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".coopik-write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as err:
        raise ResultsError(f"cannot write the study folder {out}: {err}", folder=out) from None


def _points(points: Any) -> None:
    from coopik.paths.sampling import count

    count(points, "points")  # an integer in [2, coopik.paths.MAX_POINTS]


def _check_inputs(paths, algorithms, runs, points, workers, scheduler=None) -> None:
    from coopik.paths import get as get_path
    from coopik.solvers import get_solver

    for p in paths:
        get_path(p)  # unknown names raise InputError listing the valid ones
    for a in list(algorithms) + ([PART2_ALGORITHM] if runs else []):
        get_solver(a)
    if isinstance(runs, bool) or not isinstance(runs, int) or runs < 0:
        raise InputError(f"runs must be an integer >= 0, got {runs!r}", name="runs")
    _points(points)
    check_engine(workers, scheduler)
    problem = too_many_jobs(
        len(paths) * (len(algorithms) + runs), f"{len(paths)} paths x ({len(algorithms)} + {runs} runs)"
    )
    if problem is not None:
        raise InputError(problem, name="runs")
    if not paths:
        raise InputError("no paths to run", name="paths")
    if not algorithms and not runs:
        raise InputError("nothing to run: no algorithms for part 1 and runs = 0", name="algorithms")


def _plan(out, jobs, workers, scheduler, progress, config, report) -> StudyPlan:
    status = {id(j): job_status(j) for j in jobs}
    todo = sum(s != "complete" for s in status.values())
    workers = workers or os.cpu_count() or 1
    workers = max(1, min(workers, todo)) if todo else 1
    return StudyPlan(out, jobs, status, workers, scheduler, progress, config, report)


def plan_study(
    paths: Sequence[str] | None = None,
    algorithms: Sequence[str] | None = None,
    runs: int = 25,
    points: int = 200,
    seed: int = 1,
    workers: int | None = None,
    out: str | Path = Path("results/study"),
    progress: bool = True,
    scheduler: str | None = None,
) -> StudyPlan:
    """Check the comparison study's inputs and build its jobs (see :func:`run_study` for the arguments).

    Raises:
        CoopikError: bad input (nothing is written), or a study folder that cannot be written.
    """
    paths = list(paths) if paths else list(STUDY_PATHS)
    algorithms = list(algorithms) if algorithms else list(PART1_ALGORITHMS)
    _check_inputs(paths, algorithms, runs, points, workers, scheduler)
    out = Path(out)
    _writable(out)
    jobs = study_jobs(paths, algorithms, runs, points, seed, out)
    config = {"paths": paths, "algorithms": algorithms, "runs": runs, "points": points, "seed": seed}
    return _plan(out, jobs, workers, scheduler, progress, config, functools.partial(paper_report, out, runs))


def plan_study_file(
    file: str | Path,
    out: str | Path | None = None,
    points: int | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool = True,
) -> StudyPlan:
    """Check a study file and build its grid's jobs (see :func:`run_study_file` for the arguments).

    Raises:
        CoopikError: a bad file or input (nothing is written), or a study folder that cannot be written.
    """
    if points is not None:
        _points(points)
    check_engine(workers, scheduler)
    study = load_study_file(file)
    out = Path(out) if out is not None else study.output_dir
    jobs = study_file_jobs(study, out, points)
    _writable(out)
    config = {
        "file": str(study.source),
        "tasks": [str(t.source) for t in study.tasks],
        "algorithms": study.algorithms,
        "seeds": study.seeds,
        "settings": study.settings,
        "points": points if points is not None else study.points,
    }
    report = functools.partial(grid_report, out, study.name, study.source, list(study.settings))
    return _plan(out, jobs, workers, scheduler, progress, config, report)


def run_plan(plan: StudyPlan) -> StudyResult:
    """Run the plan's jobs that are not complete, then write the report, ``results.csv`` and ``study.json``.

    A job that fails is listed in :attr:`StudyResult.failures` (the others are saved and
    reported); :meth:`StudyResult.raise_for_failures` raises for them.

    Raises:
        CoopikError: the Dask scheduler cannot be reached or has no workers.
    """
    from coopik.run.result import TrackingResult

    started = time.strftime("%Y-%m-%dT%H:%M:%S%z")
    start = time.perf_counter()
    outcomes, failures, where, stored = execute(plan.jobs, plan.status, plan.workers, plan.scheduler, plan.progress)
    wall = time.perf_counter() - start

    results = {
        id(j): stored.get(id(j)) or TrackingResult.load(j.folder)
        for j in plan.jobs
        if plan.status[id(j)] == "complete" or id(j) in stored
    }
    rows = [result_row(j, results[id(j)]) for j in plan.jobs if id(j) in results]
    report = plan.report(plan.jobs, results)
    written = [write_results_csv(plan.out, rows)] + report.files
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
    write_study_record(plan.out, this, plan.config, plan.jobs, outcomes, failures, written)
    return StudyResult(
        out=plan.out,
        jobs=len(plan.jobs),
        ran=counts["ran"],
        resumed=counts["resumed"],
        skipped=counts["skipped"],
        failures=[(j.name, e) for j, e in failures],
        rows=rows,
        files=written,
        table=report.table,
        missed=report.missed,
        wall_time=wall,
        workers=where["workers"],
        scheduler=where["scheduler"],
    )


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
) -> StudyResult:
    """Run the paper's comparison study and write its tables and figures.

    Part 1 tracks every path with every algorithm from the part-1 initial configuration
    (Table 2, Figs. 6-12); part 2 repeats SDE ``runs`` times per path from the part-2 initial
    configuration, run ``i`` (1-based) with seed ``seed + i - 1`` (Fig. 13). Jobs are saved to
    ``out/part1/<algorithm>/<path>/`` and ``out/part2/<path>/run_XX/``, and
    :func:`coopik.report.write_report` writes the tables and figures.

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
        The study's result: its ``missed`` lists the SDE jobs with points that missed the
        tolerance, ``failures`` the jobs that failed.

    Raises:
        CoopikError: bad input (before any work), or a Dask scheduler that cannot be used.
    """
    return run_plan(plan_study(paths, algorithms, runs, points, seed, workers, out, progress, scheduler))


def run_study_file(
    file: str | Path,
    out: str | Path | None = None,
    points: int | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool = True,
) -> StudyResult:
    """Run a study file's grid, and write ``results.csv`` and ``summary.md``.

    Each job is saved to ``out/<task>/<algorithm>/[<settings>/]seed_<s>/``.

    Args:
        file: the YAML study file (see :func:`load_study_file`).
        out: the study folder (default: the file's ``output.dir``).
        points: points per path, overriding the file and the tasks.
        workers: worker processes of the LocalCluster (default ``os.cpu_count()``).
        scheduler: the address of a running Dask scheduler, instead of a LocalCluster.
        progress: show one progress bar over the jobs.

    Returns:
        The study's result: its ``missed`` lists the jobs with points that missed their
        tolerance, ``failures`` the jobs that failed.

    Raises:
        CoopikError: a bad file or input (before any work), or a Dask scheduler that cannot be used.
    """
    return run_plan(plan_study_file(file, out, points, workers, scheduler, progress))
