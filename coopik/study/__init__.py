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

Each study is checked and planned (:func:`plan_study`, :func:`plan_study_file`), then run
(:func:`run_plan`), which returns a :class:`StudyResult`; :func:`run_study` and
:func:`run_study_file` do both. Nothing prints but the progress bar: the ``coopik study``
command prints the result.

Each job is one :func:`~coopik.run.tracking.track_path` on a Dask worker (:mod:`.worker`), which
sends the three result files back; the client writes them into the job's folder and loads
them again to check them before it counts the job done (:mod:`.results`). A worker that dies
mid-job loses only that job's unsaved work: the job runs again on another worker
(:mod:`.engine`); studies run one after another can share one LocalCluster
(:func:`local_cluster`). A folder that already holds a complete run of the same job is kept and
skipped, and a partial one is resumed with the same per-point seeds, so the numbers equal an
uninterrupted run; an interrupted study therefore continues where it stopped.
``out/study.json`` records what ran, where, and how long it took; every study also writes
``out/results.csv``.

The modules: :mod:`.jobs` (what a job is, and its state on disk), :mod:`.worker` (a job run
in a worker), :mod:`.engine` (Dask), :mod:`.results` (the files on disk), :mod:`.reports`
(tables, figures, ``summary.md``), :mod:`.study_file` (YAML grids) and :mod:`.run` (check,
build, run, report).
"""

from __future__ import annotations

from coopik.study.engine import local_cluster
from coopik.study.jobs import PART1_ALGORITHMS, PART2_ALGORITHM, STUDY_PATHS, GridJob, StudyJob, job_status, study_jobs
from coopik.study.results import RESULTS_FILE, STUDY_FILE, SUMMARY_FILE, load_study
from coopik.study.run import StudyPlan, StudyResult, plan_study, plan_study_file, run_plan, run_study, run_study_file
from coopik.study.study_file import StudyFile, load_study_file, study_file_jobs

__all__ = [
    "STUDY_PATHS",
    "PART1_ALGORITHMS",
    "PART2_ALGORITHM",
    "RESULTS_FILE",
    "STUDY_FILE",
    "SUMMARY_FILE",
    "StudyJob",
    "GridJob",
    "StudyFile",
    "StudyPlan",
    "StudyResult",
    "study_jobs",
    "job_status",
    "load_study",
    "load_study_file",
    "study_file_jobs",
    "plan_study",
    "plan_study_file",
    "run_plan",
    "run_study",
    "run_study_file",
    "local_cluster",
]
