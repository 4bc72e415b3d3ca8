"""The study's jobs: what each tracking run is, which folder it is saved to, and what of it is on disk.

A job is one :func:`~coopik.run.tracking.track_path`: a :class:`StudyJob` of the paper's study or a
:class:`GridJob` of a study file. Either gives a worker everything it needs (``inputs()``, no
file), lists itself in ``study.json`` (``record()``) and keys its row of ``results.csv``
(``row()``).
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from coopik import paper

__all__ = [
    "STUDY_PATHS",
    "PART1_ALGORITHMS",
    "PART2_ALGORITHM",
    "StudyJob",
    "GridJob",
    "Job",
    "MAX_JOBS",
    "too_many_jobs",
    "study_jobs",
    "job_status",
]

STUDY_PATHS: tuple[str, ...] = paper.PATHS
# the paper's four, and the default solver beside them (its own column in Table 2)
PART1_ALGORITHMS: tuple[str, ...] = ("sde", "cfpso", "fpa", "kabc", "hybrid")
PART2_ALGORITHM = "sde"
# Jobs a study may have: each is a tracked run in a folder of its own, and the plan lists them
# all before the first runs; the paper's study has 40.
MAX_JOBS = 10_000


def too_many_jobs(count: int, how: str) -> str | None:
    """Why a study of ``count`` jobs (``how``: the product that gives it) is refused, or None within :data:`MAX_JOBS`."""
    if count <= MAX_JOBS:
        return None
    return (
        f"{how} = {count} jobs, more than the {MAX_JOBS} a study may have (coopik.study.jobs.MAX_JOBS); "
        "split the study, or raise that cap"
    )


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
        """What :func:`~coopik.run.tracking.track_path` gets, as a worker receives it (no file needed)."""
        from coopik.paths import get as get_path

        return {
            "path": get_path(self.path)(self.points),
            "relative": paper.RELATIVE,
            "x0": self.x0,
            "settings": None,
            "objective": None,
            "robot": None,
            "max_step": False,  # the paper's study judges what the paper judged: the tolerance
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
    relative: np.ndarray = field(repr=False)  # [m]
    x0: np.ndarray = field(repr=False)  # [m or rad]
    settings: Any = field(repr=False)  # the solver's settings object (the task's, with the swept values)
    objective: Any = field(repr=False)  # ProblemSettings (the task's solver.objective)
    robot: dict = field(repr=False)  # coopik.study.worker.robot_payload(robot): rebuilds the robot in any process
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
        """What :func:`~coopik.run.tracking.track_path` gets, as a worker receives it (no file needed)."""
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
    from coopik.run.checks import resolve_objective
    from coopik.solvers import get_solver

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
