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
"""

from __future__ import annotations

import csv
import json
import os
import platform
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from .exceptions import InputError, ResultsError
from .ik import IKSolution, check_reach, resolve_objective, warm_up
from .optimizers import as_seed
from .problem import ProblemSettings, relative_array
from .robot import CooperativeRobot
from .solvers import DEFAULT_ALGORITHM, PHASES, SolvedPoints, get_solver

__all__ = ["TrackingResult", "track_path", "load_result", "CHECKPOINT_INTERVAL"]

TRAJECTORY = "trajectory.csv"
METRICS = "metrics.csv"
SUMMARY = "summary.json"
CHECKPOINT_INTERVAL = 0.5  # [s] at most this long between summary.json rewrites (what an interrupt can cost)
FIRST_CHUNK = 64  # points in the first call of a compiled solver (the calls then grow), so progress shows at once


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
        """Write ``trajectory.csv``, ``metrics.csv`` and ``summary.json`` into ``folder``."""
        _ResultWriter(Path(folder), self).write_summary(self)
        return Path(folder)

    @classmethod
    def load(cls, folder: str | Path) -> "TrackingResult":
        """Read a results folder written by :meth:`save` or by :func:`track_path` (even a partial one)."""
        return load_result(folder)


def _float(v) -> float | None:
    v = float(v)
    return v if np.isfinite(v) else None


def _floats(a) -> list:
    return [_float(v) for v in np.asarray(a).ravel()]


def _trajectory_row(result: TrackingResult, k: int) -> list:
    return [k] + [repr(float(v)) for v in result.x[k]]


def _metrics_row(result: TrackingResult, k: int) -> list:
    row = [k] + [repr(float(v)) for v in result.path[k]]
    row += [repr(float(v)) for v in result.errors[k]]
    row += [repr(float(v)) for v in result.positions[k].ravel()]
    row += [repr(float(result.motion[k])), repr(float(result.max_step[k])), repr(float(result.time[k]))]
    row += [int(result.generations[k]), int(result.evaluations[k]), int(result.found[k]), int(result.in_bounds[k])]
    return row + [str(result.phase[k])]


class _ResultWriter:
    """Appends one point at a time, so a run that stops keeps every point it solved.

    Opening it (re)writes both CSV files with the points ``result`` already holds, through a
    temporary file and a rename, so a half-written row of an interrupted run never survives.
    """

    def __init__(self, folder: Path, result: TrackingResult):
        self.folder = folder
        try:
            folder.mkdir(parents=True, exist_ok=True)
            for name, header, row in ((TRAJECTORY, ["k"] + result.joint_names, _trajectory_row),
                                      (METRICS, _metric_columns(result.end_effectors), _metrics_row)):  # fmt: skip
                tmp = folder / (name + ".tmp")
                with open(tmp, "w", newline="") as f:
                    writer = csv.writer(f)
                    writer.writerow(header)
                    writer.writerows(row(result, k) for k in range(result.completed))
                os.replace(tmp, folder / name)
        except OSError as err:
            raise ResultsError(f"cannot write the results folder {folder}: {err}") from None

    def append_rows(self, result: TrackingResult, start: int, stop: int) -> None:
        """Append points ``start .. stop - 1`` of ``result`` to both CSV files."""
        try:
            for name, row in ((TRAJECTORY, _trajectory_row), (METRICS, _metrics_row)):
                with open(self.folder / name, "a", newline="") as f:
                    csv.writer(f).writerows(row(result, k) for k in range(start, stop))
        except OSError as err:
            raise ResultsError(f"cannot write points {start}..{stop - 1} to {self.folder}: {err}") from None

    def write_summary(self, result: TrackingResult) -> None:
        tmp = self.folder / (SUMMARY + ".tmp")
        try:
            tmp.write_text(json.dumps(result.summary(), indent=2))
            os.replace(tmp, self.folder / SUMMARY)
        except OSError as err:
            raise ResultsError(f"cannot write {self.folder / SUMMARY}: {err}") from None


def _metric_columns(end_effectors: list[str]) -> list[str]:
    cols = ["k", "target_x", "target_y", "target_z"]
    cols += [f"error_{e}" for e in end_effectors]
    cols += [f"{e}_{a}" for e in end_effectors for a in "xyz"]
    return cols + ["motion", "max_step", "time", "generations", "evaluations", "found", "in_bounds", "phase"]


def _read_rows(path: Path, count: int, width: int, text_columns: int = 0) -> tuple[list[str], np.ndarray, list[list[str]]]:
    # Only the first `count` rows are trusted: summary.json is written after the rows of a
    # point, so a row past its count may be half-written by an interrupted run.
    try:
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
    except OSError as err:
        raise ResultsError(f"cannot read {path}: {err}") from None
    if not rows or len(rows[0]) != width:
        raise ResultsError(f"{path}: expected a header of {width} columns")
    body = [r for r in rows[1:] if r][:count]
    if len(body) < count:
        raise ResultsError(f"{path} holds {len(body)} rows, but {SUMMARY} records {count} solved points")
    numeric = width - text_columns
    try:
        data = np.array([[float(v) for v in r[:numeric]] for r in body], dtype=float).reshape(count, numeric)
    except ValueError as err:
        raise ResultsError(f"{path}: a row is malformed: {err}") from None
    return rows[0], data, [r[numeric:] for r in body]


def load_result(folder: str | Path) -> TrackingResult:
    """Read a results folder (see :meth:`TrackingResult.load`)."""
    folder = Path(folder)
    if not (folder / SUMMARY).is_file():
        raise ResultsError(f"{folder} is not a coopik results folder (no {SUMMARY})")
    try:
        s = json.loads((folder / SUMMARY).read_text())
        ees = [str(e) for e in s["end_effectors"]]
        joints = [str(j) for j in s["joint_names"]]
        k = int(s["completed"])
        n = len(ees)
        header, traj, _ = _read_rows(folder / TRAJECTORY, k, 1 + len(joints))
        _, met, text = _read_rows(folder / METRICS, k, len(_metric_columns(ees)), text_columns=1)
        phase = np.array([t[0] for t in text], dtype="<U7")
        unknown = sorted(set(phase.tolist()) - set(PHASES))
        if unknown:
            raise ResultsError(f"{folder / METRICS}: unknown phase(s) {', '.join(unknown)}; expected one of {', '.join(PHASES)}")
        c = 4 + n
        return TrackingResult(
            path=np.array(s["path"], dtype=float).reshape(-1, 3),
            relative=np.array(s["relative"], dtype=float).reshape(-1, 3),
            x0=np.array(s["x0"], dtype=float),
            x=traj[:, 1:],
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
            joint_names=header[1:],
            end_effectors=ees,
            algorithm=str(s["algorithm"]),
            seed=int(s["seed"]),
            settings=dict(s["settings"]),
            objective=dict(s["objective"]),
            model=s.get("model"),
            warm_start=bool(s.get("warm_start", False)),
        )
    except ResultsError:
        raise
    except (OSError, json.JSONDecodeError, KeyError, TypeError, ValueError, IndexError) as err:
        raise ResultsError(f"{folder / SUMMARY}: not a valid coopik summary ({type(err).__name__}: {err})") from None


def _empty_result(robot, path, relative, x0, algorithm, seed, settings, objective, warm_start) -> TrackingResult:
    D, n = robot.dof, robot.n_ee
    return TrackingResult(
        path=path, relative=relative, x0=x0,
        x=np.empty((0, D)), errors=np.empty((0, n)), positions=np.empty((0, n, 3)),
        motion=np.empty(0), max_step=np.empty(0), time=np.empty(0),
        generations=np.empty(0, dtype=int), evaluations=np.empty(0, dtype=int),
        found=np.empty(0, dtype=bool), in_bounds=np.empty(0, dtype=bool), phase=np.empty(0, dtype="<U7"),
        joint_names=list(robot.joint_names), end_effectors=list(robot.end_effectors),
        algorithm=algorithm, seed=seed, settings=settings.to_dict(), objective=objective.to_dict(),
        model=robot.spec, warm_start=warm_start, _robot=robot,
    )  # fmt: skip


def _append(result: TrackingResult, solved: SolvedPoints, x_prev: np.ndarray, positions: np.ndarray, lower, upper) -> None:
    """Add a chunk of solved points; motion and steps are measured from each point's x_prev."""
    prevs = np.vstack([x_prev[None], np.clip(solved.x[:-1], lower, upper)])
    steps = np.abs(solved.x - prevs)
    result.x = np.vstack([result.x, solved.x])
    result.errors = np.vstack([result.errors, solved.errors])
    result.positions = np.concatenate([result.positions, positions])
    result.motion = np.append(result.motion, np.sqrt((steps**2).sum(axis=1)))
    result.max_step = np.append(result.max_step, steps.max(axis=1))
    result.in_bounds = np.append(result.in_bounds, np.all((solved.x >= lower) & (solved.x <= upper), axis=1))
    for name in ("time", "generations", "evaluations", "found", "phase"):
        setattr(result, name, np.append(getattr(result, name), getattr(solved, name)))


def _truncate(result: TrackingResult, count: int) -> None:
    """Keep the first ``count`` points (what the files hold when a chunk's write was interrupted)."""
    for name in ("x", "errors", "positions", "motion", "max_step", "time", "generations", "evaluations", "found",
                 "in_bounds", "phase"):  # fmt: skip
        setattr(result, name, getattr(result, name)[:count])


def _resumable(previous: TrackingResult, fresh: TrackingResult, folder: Path) -> None:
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
        ``result.found`` / ``result.failed``; tracking goes on from it.
    """
    solver = get_solver(algorithm)
    settings = solver.check_settings(settings)
    objective = resolve_objective(objective, solver)
    try:
        path = np.asarray(path, dtype=float)
    except (TypeError, ValueError):
        raise InputError("path must be numbers of shape (M, 3)") from None
    if path.ndim != 2 or path.shape[1] != 3 or path.shape[0] < 1:
        raise InputError(f"path must have shape (M, 3) with M >= 1, got {path.shape}")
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
        out = Path(out)
        if (out / SUMMARY).is_file() and not (resume or overwrite):
            raise ResultsError(
                f"{out} holds a saved run already; resume it (resume=True, --resume) "
                "or replace it (overwrite=True, --overwrite)"
            )
        if resume and (out / SUMMARY).is_file():
            previous = load_result(out)
            _resumable(previous, result, out)
            previous._robot = robot
            result = previous
        writer = _ResultWriter(out, result)
        writer.write_summary(result)

    M = path.shape[0]
    seeds = solver.point_seeds(seed, M)
    lower, upper = robot.bounds
    start = saved = result.completed
    # a slightly infeasible solution (strict_bounds off) must not make the next x_prev invalid
    x_prev = np.clip(result.x[-1], lower, upper) if start else x0
    warm_up(robot, algorithm)  # so the first point's time is solving, not compiling
    bar = _progress(M, start, algorithm, progress)
    chunk, checkpoint = (FIRST_CHUNK if solver.batched else 1), time.perf_counter()
    try:
        k = start
        while k < M:
            stop = min(M, k + chunk)
            begin = time.perf_counter()
            solved = solver.track(robot, path[k:stop], relative, x_prev, objective, settings, seeds[k:stop],
                                  warm_start=warm_start)  # fmt: skip
            if solver.batched and time.perf_counter() - begin < 0.25 * CHECKPOINT_INTERVAL:
                chunk *= 2  # compiled solvers: fewer, longer calls, so per-call costs stay small
            _append(result, solved, x_prev, robot.positions(solved.x), lower, upper)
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
        if writer is not None and (result.completed != saved or k < M):
            _truncate(result, saved)  # the files hold exactly what the summary will say
            writer.write_summary(result)
    return result


def _solution(result: TrackingResult, k: int) -> IKSolution:
    """Point ``k`` of a result as an :class:`IKSolution` (for ``on_point`` callbacks)."""
    return IKSolution(
        x=result.x[k], errors=result.errors[k], motion=float(result.motion[k]), max_step=float(result.max_step[k]),
        found=bool(result.found[k]), in_bounds=bool(result.in_bounds[k]), fun=float("nan"),
        generations=int(result.generations[k]), evaluations=int(result.evaluations[k]), time=float(result.time[k]),
        phase=str(result.phase[k]),
    )  # fmt: skip


def _progress(total: int, initial: int, algorithm: str, enabled: bool):
    if not enabled:
        return None
    from tqdm.auto import tqdm

    # disable=None: no bar when stderr is not a terminal (logs, pipes)
    return tqdm(total=total, initial=initial, desc=f"tracking ({algorithm})", unit="pt", dynamic_ncols=True, disable=None)
