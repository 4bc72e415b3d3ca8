"""TrackingResult: a tracked path's per-point configurations and metrics, its summary, save and load.

A results folder holds the joint trajectory (``trajectory.csv``), the per-point metrics
(``metrics.csv``) and ``summary.json`` (see :mod:`coopik.run.result_files` for the rows and their
checksums, :mod:`coopik.run.checkpoint` for how a run writes them); a run with orientation targets
or collision avoidance also holds each point's orientation errors [rad] and clearance [m], and
its goals. Loading keeps the longest consistent prefix of the points the summary counts, warns
(:class:`ResultsWarning`) naming the file and line of the first bad row, and reports the number
of points dropped as ``result.dropped``.
"""

from __future__ import annotations

import platform
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from coopik._core.phases import PHASES
from coopik._core.version import __version__
from coopik.exceptions import ResultsError, ResultsWarning
from coopik.run.result_files import read_run

if TYPE_CHECKING:
    from coopik.model.robot import CooperativeRobot
    from coopik.solvers import SolvedPoints

__all__ = ["TrackingResult", "ResultsWarning", "load_result"]

# the fields with one entry per solved point
_PER_POINT = (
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
)


@dataclass
class TrackingResult:
    """A tracked path: per-point configurations and metrics, and how the run was set up."""

    path: np.ndarray  # (M, 3) master end-effector targets p_1*(k) [m]
    relative: np.ndarray  # (n_ee - 1, 3) p_k* - p_1* in the world frame [m], or (M, n_ee - 1, 3) per point
    x0: np.ndarray  # (D,) initial configuration [m or rad per variable]
    x: np.ndarray  # (K, D) solved configurations [m or rad], K <= M points done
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
    joint_names: list[str]  # the D decision variables, in x order
    end_effectors: list[str]  # the frames, master first
    algorithm: str  # a name of coopik.algorithms()
    seed: int  # the run's seed (each point's own seed is drawn from it)
    settings: dict  # the optimizer's settings
    objective: dict  # the objective's settings (ProblemSettings)
    model: dict | None = None  # CooperativeRobot.spec, to rebuild the robot
    warm_start: bool = False  # each point's population was seeded with the previous solution
    model_hash: dict | None = None  # model_hash(robot): what a resumed run must be solved with
    goals: dict | None = None  # coopik.goals.Goals.summary(): orientation targets and collision avoidance (None: none)
    orientation_errors: np.ndarray | None = None  # (K, n_ee) [rad] angle off each orientation target (NaN: free)
    clearance: np.ndarray | None = None  # (K,) [m] least distance between the checked collision objects
    continuity: dict | None = (
        None  # {"max_step": asked per kind and joint, "allowed": (D,) per variable} [m or rad]; None: not checked
    )
    jump_joint: np.ndarray | None = None  # (K,) int: the variable that jumps at each point (-1: none)
    jump_step: np.ndarray | None = None  # (K,) [m or rad] its step from the point before (0: no jump)
    dropped: int = field(default=0, compare=False)  # points the summary counted but the files did not hold intact
    dropped_note: str = field(default="", compare=False)  # which row was bad and why (when dropped > 0)
    _robot: CooperativeRobot | None = field(default=None, repr=False, compare=False)

    def __post_init__(self):
        # the goals' arrays exist whenever the run has the goals (NaN: not measured), so a run's
        # metrics.csv has their columns from its first checkpoint, before any point is solved
        k, n = self.completed, len(self.end_effectors)
        if self.orientation_errors is None and (self.goals or {}).get("orientation") is not None:
            self.orientation_errors = np.full((k, n), np.nan)
        if self.clearance is None and (self.goals or {}).get("collision") is not None:
            self.clearance = np.full(k, np.nan)
        if self.continuity is not None and self.jump_joint is None:
            self.jump_joint, self.jump_step = np.full(k, -1, dtype=np.int64), np.zeros(k)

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
        from coopik.goals.positions import stacked_targets  # here: reading a run needs no kinematics

        return stacked_targets(self.path, self.relative)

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
    def angle_tolerance(self) -> float:
        """[rad] the orientation targets' tolerance (``orientation_tolerance``, else the position tolerance's number)."""
        value = self.objective.get("orientation_tolerance")
        return self.tolerance if value is None else float(value)

    @property
    def orientation_rms(self) -> np.ndarray | None:
        """(n_ee,) RMS orientation error over the solved points [rad] (NaN: free), or None without targets."""
        if self.orientation_errors is None:
            return None
        if self.completed == 0:
            return np.full(len(self.end_effectors), np.nan)
        return np.sqrt(np.mean(self.orientation_errors**2, axis=0))

    @property
    def asked_clearance(self) -> float | None:
        """[m] the least distance the run asked the collision objects to keep, or None without collision avoidance."""
        collision = (self.goals or {}).get("collision")
        return None if collision is None else float(collision["clearance"])

    @property
    def too_close(self) -> np.ndarray:
        """Indices (0-based) of the solved points closer than the asked clearance (none without collision avoidance)."""
        if self.clearance is None:
            return np.empty(0, dtype=np.int64)
        return np.flatnonzero(self.clearance < (self.asked_clearance or 0.0))

    @property
    def jumps(self) -> list[dict]:
        """The points reached only by a jump: point, joint, step [m or rad] and the step allowed."""
        if self.jump_joint is None:
            return []
        allowed = (self.continuity or {}).get("allowed") or [float("nan")] * len(self.joint_names)
        return [
            {
                "point": int(k),
                "joint": self.joint_names[int(self.jump_joint[k])],
                "step": float(self.jump_step[k]),
                "allowed": float(allowed[int(self.jump_joint[k])]),
            }
            for k in np.flatnonzero(self.jump_joint >= 0)
        ]

    @property
    def failed(self) -> np.ndarray:
        """Indices (0-based) of the solved points that missed the tolerance."""
        return np.flatnonzero(~self.found)

    def add_points(self, solved: SolvedPoints, positions: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> None:
        """Append a chunk of solved points, with their end-effector positions (C, n_ee, 3) [m].

        ``in_bounds`` is recomputed from ``solved.x`` and the bounds ``lower``, ``upper`` (D,).
        """
        k, c, n = self.completed, solved.x.shape[0], len(self.end_effectors)
        for name, width in (("orientation_errors", (n,)), ("clearance", ())):
            before, added = getattr(self, name), getattr(solved, name)
            if before is None and added is None:
                continue
            # either side unmeasured (NaN), so the goals' arrays always count every point
            before = np.full((k, *width), np.nan) if before is None else before
            added = np.full((c, *width), np.nan) if added is None else np.asarray(added, dtype=float)
            setattr(self, name, np.concatenate([before, added]))
        self.x = np.vstack([self.x, solved.x])
        self.errors = np.vstack([self.errors, solved.errors])
        self.positions = np.concatenate([self.positions, positions])
        self.in_bounds = np.append(self.in_bounds, np.all((solved.x >= lower) & (solved.x <= upper), axis=1))
        for name in ("motion", "max_step", "time", "generations", "evaluations", "found", "phase"):
            setattr(self, name, np.append(getattr(self, name), getattr(solved, name)))
        if self.jump_joint is not None:
            joint = np.full(c, -1, dtype=np.int64) if solved.jump_joint is None else solved.jump_joint
            step = np.zeros(c) if solved.jump_step is None else solved.jump_step
            self.jump_joint, self.jump_step = np.append(self.jump_joint, joint), np.append(self.jump_step, step)

    def keep_first(self, count: int) -> None:
        """Drop every point after the first ``count`` (what the files hold when a write was cut short)."""
        for name in _PER_POINT + ("orientation_errors", "clearance", "jump_joint", "jump_step"):
            if getattr(self, name) is not None:
                setattr(self, name, getattr(self, name)[:count])

    def robot(self) -> CooperativeRobot:
        """The robot the path was tracked with (rebuilt from :attr:`model` when loaded)."""
        if self._robot is None:
            from coopik.model.robot import CooperativeRobot

            if self.model is None:
                raise ResultsError("this result does not record its robot model")
            self._robot = CooperativeRobot.from_spec(self.model)
        return self._robot

    def summary(self, inputs: bool = True) -> dict:
        """The figures of ``summary.json``.

        Args:
            inputs: include the run's inputs (``relative``, ``x0``, ``path``, ``goals``); False
                leaves None in their places, for a writer that has their text from an earlier
                checkpoint.

        A run with orientation targets adds ``orientation_rms`` and ``orientation_max`` [rad]
        per end-effector (None for a free one); one with collision avoidance ``clearance_min``
        [m] and ``points_too_close`` (the points closer than the asked clearance).
        """
        import numba
        import pinocchio

        k = self.completed
        summary = {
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
            "relative": self.relative.tolist() if inputs else None,
            "x0": self.x0.tolist() if inputs else None,
            "path": self.path.tolist() if inputs else None,
            "goals": self.goals if inputs else None,
            "versions": {
                "coopik": __version__,
                "pinocchio": pinocchio.__version__,
                "numpy": np.__version__,
                "numba": numba.__version__,
                "python": platform.python_version(),
            },
        }
        return _with_goal_figures(summary, self)

    def save(self, folder: str | Path) -> Path:
        """Write ``trajectory.csv``, ``metrics.csv`` and ``summary.json`` into ``folder``.

        Raises:
            ResultsError: another run is writing ``folder``, or it cannot be written.
        """
        from coopik.run.checkpoint import ResultWriter

        with ResultWriter(Path(folder)) as writer:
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


def _with_goal_figures(summary: dict, result: TrackingResult) -> dict:
    """``summary`` with the orientation errors and clearance figures after the points outside the bounds."""
    figures = {}
    k = result.completed
    if result.orientation_errors is not None:
        worst = result.orientation_errors.max(axis=0) if k else result.orientation_rms
        figures["orientation_rms"] = dict(zip(result.end_effectors, _floats(result.orientation_rms)))  # [rad]
        figures["orientation_max"] = dict(zip(result.end_effectors, _floats(worst)))  # [rad]
    if result.clearance is not None:
        figures["clearance_min"] = _float(result.clearance.min()) if k else None  # [m]
        figures["points_too_close"] = [int(i) for i in result.too_close]
    if result.continuity is not None:
        figures["continuity"] = result.continuity  # the steps allowed: read back by load_result
        figures["jumps"] = result.jumps
    if not figures:
        return summary
    keys = list(summary)
    at = keys.index("points_outside_bounds") + 1
    return {key: summary[key] for key in keys[:at]} | figures | {key: summary[key] for key in keys[at:]}


def _float(v) -> float | None:
    v = float(v)
    return v if np.isfinite(v) else None


def _floats(a) -> list:
    return [_float(v) for v in np.asarray(a).ravel()]


def load_result(folder: str | Path) -> TrackingResult:
    """Read a results folder (see :meth:`TrackingResult.load`).

    The points the summary counts are checked row by row (k = 0, 1, ... in both CSV files,
    both checksums right). From the first that fails on, points are dropped, with a
    :class:`ResultsWarning` naming the file and line and why, rather than refusing a folder
    that holds thousands of good points for one torn row; ``result.dropped`` counts them and
    ``result.dropped_note`` repeats the warning.
    """
    result = TrackingResult(**read_run(Path(folder)))
    if result.dropped:
        warnings.warn(result.dropped_note, ResultsWarning, stacklevel=2)
    return result
