"""Cooperative path tracking (the paper's Fig. 4): :func:`track_path`, and :func:`track_object` for a held object.

For every point k of the master's path, the IK is solved with x_prev = x(k-1) (x0 at the
first point), so the trajectory moves least. The solver gets the points in chunks: one at a
time for the population algorithms, growing runs of points for the compiled local solvers
(``lm``, ``hybrid``), which loop over them without Python. With an output folder, each
chunk is appended to ``trajectory.csv`` and ``metrics.csv`` at once and ``summary.json`` is
rewritten at most every :data:`CHECKPOINT_INTERVAL` seconds (and at the end, or when
interrupted), so an interrupted run keeps what it solved and ``resume=True`` continues it
with the same numbers an uninterrupted run gives (each point has its own seed, drawn from
the run's seed).

The results and their folder live in :mod:`coopik.run.result` (:class:`TrackingResult`),
:mod:`coopik.run.result_files` (the rows and their checksums) and :mod:`coopik.run.checkpoint` (the
lock, the checkpoints, the resume checks); their names are importable from here as well.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from coopik._core.seeds import as_seed
from coopik.exceptions import InputError
from coopik.goals import Goals, resolve_goals
from coopik.goals.positions import relative_at, relative_for_path, stacked_targets
from coopik.model.robot import CooperativeRobot
from coopik.paths import MAX_POINTS
from coopik.poses import ObjectPoses, as_grasps, master_and_relative
from coopik.problem.paper_objective import ProblemSettings
from coopik.run.checkpoint import CHECKPOINT_INTERVAL, LOCK, ResultWriter, model_hash, open_output
from coopik.run.checkpoint import ResultWriter as _ResultWriter  # noqa: F401  (the names before the split, for callers)
from coopik.run.checkpoint import fsync_folder as _fsync_folder  # noqa: F401
from coopik.run.checkpoint import lock_folder as _lock_folder  # noqa: F401
from coopik.run.ik import IKSolution, check_reach, resolve_objective, warm_up
from coopik.run.result import ResultsWarning, TrackingResult, load_result
from coopik.run.result_files import CHECKSUMS, METRICS, RUN_FILES, SUMMARY, TRAJECTORY
from coopik.solvers import DEFAULT_ALGORITHM, Solver, get_solver

__all__ = [
    "TrackingResult",
    "ResultsWarning",
    "track_path",
    "track_object",
    "load_result",
    "model_hash",
    "CHECKPOINT_INTERVAL",
    "FIRST_CHUNK",
    "TRAJECTORY",
    "METRICS",
    "SUMMARY",
    "RUN_FILES",
    "CHECKSUMS",
    "LOCK",
]

FIRST_CHUNK = 64  # points in the first call of a compiled solver (the calls then grow), so progress shows at once


@dataclass(frozen=True)
class _Inputs:
    """What :func:`track_path` was asked to do, checked."""

    algorithm: str  # its name
    solver: Solver  # the algorithm's solver
    settings: Any  # its settings (the solver's settings class), checked
    objective: ProblemSettings  # resolved for the solver
    path: np.ndarray  # (M, 3) [m]
    relative: np.ndarray  # (n_ee - 1, 3) or, per point, (M, n_ee - 1, 3) [m]
    x0: np.ndarray  # (D,) within the bounds
    seed: int  # the run's seed
    goals: Goals | None = None  # orientation targets and collision avoidance (None: positions only)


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
    orientation=None,
    collision=None,
    obstacles=None,
    object_rotations: np.ndarray | None = None,
    object_positions: np.ndarray | None = None,
    object_shape=None,
) -> TrackingResult:
    """Track a master path with the cooperative IK, point by point (paper Fig. 4).

    The inputs are checked first (every target against the robot's reach, so no run dies
    midway), then the result is built (and ``out`` locked and set up, or the saved run read
    back), then the points are solved chunk by chunk; the result is the report.

    Args:
        robot: the cooperative robot.
        path: (M, 3) master end-effector targets [m].
        relative: (n_ee - 1, 3) vectors p_k* - p_1* in the world frame [m], the same at every
            point, or (M, n_ee - 1, 3) one set per point (a held object that turns, see
            :func:`coopik.track_object`).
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
        orientation: one :class:`~coopik.goals.Orientation` (or None: free) per end-effector,
            in the world frame, or None; see :mod:`coopik.goals`.
        collision: collision avoidance: a :class:`~coopik.goals.CollisionSettings`, a mapping
            of its fields, True (clearance 0.02 m), False (off) or None: on with the defaults
            where the model has collision geometry, off for the paper's population algorithms
            (:func:`coopik.goals.collision_default`).
        obstacles: :class:`coopik.Obstacle` shapes fixed in the world (or task-file mappings),
            checked against every link.
        object_rotations: (M, 3, 3) the held object's rotation at each point, which orientation
            targets with ``frame="object"`` turn with (:func:`track_object` passes its poses').
        object_positions: (M, 3) [m] the held object's origin at each point (with ``object_shape``).
        object_shape: the held object's shape (a box, cylinder or mesh :class:`coopik.Obstacle`
            placed in the object's frame), a collision body at each point's pose, checked against
            the obstacles and the links but the grippers (:func:`track_object` passes the poses).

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
    inputs = _check(robot, path, relative, x0, algorithm, settings, rng, objective, resume=resume, overwrite=overwrite)
    goals = resolve_goals(
        robot,
        orientation,
        collision,
        inputs.path.shape[0],
        object_rotations,
        obstacles=obstacles,
        object_shape=object_shape,
        object_positions=object_positions,
        algorithm=inputs.algorithm,
    )
    if goals is not None:
        inputs = replace(inputs, goals=goals)
    result = _empty_result(robot, inputs, warm_start)
    writer = None
    if out is not None:
        writer, result = open_output(
            Path(out), result, resume=resume, overwrite=overwrite, interval=CHECKPOINT_INTERVAL
        )
    _run(robot, inputs, result, writer, progress=progress, warm_start=warm_start, on_point=on_point)
    return result


def track_object(
    robot: CooperativeRobot,
    poses: ObjectPoses,
    grasps: np.ndarray,
    x0: np.ndarray,
    algorithm: str = DEFAULT_ALGORITHM,
    settings=None,
    rng: np.random.Generator | int | None = 0,
    progress: bool = True,
    **options,
) -> TrackingResult:
    """Track the poses of an object the robots hold, with grasps fixed on it.

    End-effector k's target at point m is ``p_obj(m) + R_obj(m) g_k``: the master follows its
    grasp point, and the others' offsets turn with the object (a per-point ``relative`` for
    :func:`track_path`, which does the rest).

    Args:
        robot: the cooperative robot.
        poses: the object's M poses (:class:`coopik.poses.ObjectPoses`, e.g. from
            :func:`coopik.poses.from_path`).
        grasps: (n_ee, 3) each end-effector's grasp point in the object frame [m], the master's first.
        x0: (D,) initial configuration (within the bounds).
        algorithm: as :func:`track_path`.
        settings: as :func:`track_path`.
        rng: as :func:`track_path`.
        progress: as :func:`track_path`.
        **options: the keyword options of :func:`track_path` (``objective``, ``out``,
            ``orientation``, ``collision``, ``obstacles``, ``object_shape``, ...); an orientation
            target's ``frame: object`` turns with the object, and so does ``object_shape``.

    Returns:
        The :class:`TrackingResult`; its ``path`` is the master's grasp point and its
        ``relative`` the (M, n_ee - 1, 3) offsets.

    Raises:
        InputError: ``poses`` is not an :class:`~coopik.poses.ObjectPoses`, the grasps are not
            one point per end-effector, or any error of :func:`track_path`.
    """
    if not isinstance(poses, ObjectPoses):
        raise InputError(
            f"poses must be a coopik.poses.ObjectPoses (see coopik.poses.from_path), got {type(poses).__name__}",
            name="poses",
        )
    grasps = as_grasps(grasps)
    if grasps.shape[0] != robot.n_ee:
        raise InputError(
            f"grasps has {grasps.shape[0]} points but the robot has {robot.n_ee} end-effectors "
            f"({', '.join(robot.end_effectors)}): give one grasp per end-effector, in that order",
            name="grasps",
        )
    path, relative = master_and_relative(poses, grasps)
    return track_path(
        robot,
        path,
        relative,
        x0,
        algorithm,
        settings,
        rng,
        progress,
        object_rotations=poses.rotations,
        object_positions=poses.positions,
        **options,
    )


def _check(robot, path, relative, x0, algorithm, settings, rng, objective, *, resume, overwrite) -> _Inputs:
    """The inputs of :func:`track_path`, checked before anything is written or solved."""
    if resume and overwrite:
        raise InputError(
            "resume=True and overwrite=True contradict each other: resume continues the run saved in out, "
            "overwrite replaces it; pass one of them"
        )
    solver = get_solver(algorithm)
    solver.check_robot(robot)
    settings = solver.check_settings(settings)
    objective = resolve_objective(objective, solver)
    path = _checked_path(path)
    relative = relative_for_path(relative, robot.n_ee, path.shape[0])
    x0 = robot.check_configuration(x0, "x0")
    reach = robot.reach()
    targets = stacked_targets(path, relative)
    too_far = np.linalg.norm(targets, axis=2) > reach
    if too_far.any():  # every target is checked before the first solve, so no run dies midway
        k = int(np.flatnonzero(too_far.any(axis=1))[0])
        try:
            check_reach(robot, targets[k])
        except InputError as err:
            raise InputError(f"path point {k}: {err}", name="path") from None
    return _Inputs(algorithm, solver, settings, objective, path, relative, x0, as_seed(rng))


def _checked_path(path) -> np.ndarray:
    try:
        path = np.asarray(path, dtype=float)
    except (TypeError, ValueError):
        raise InputError("path must be numbers of shape (M, 3)", name="path") from None
    if path.ndim != 2 or path.shape[1] != 3 or path.shape[0] < 1:
        raise InputError(f"path must have shape (M, 3) with M >= 1, got {path.shape}", name="path")
    if path.shape[0] > MAX_POINTS:
        raise InputError(
            f"path has {path.shape[0]} points; at most {MAX_POINTS} (coopik.paths.MAX_POINTS)", name="path"
        )
    if not np.all(np.isfinite(path)):
        bad = int(np.flatnonzero(~np.all(np.isfinite(path), axis=1))[0])
        raise InputError(f"path point {bad} is not finite: {path[bad].tolist()}", name="path")
    return path


def _empty_result(robot: CooperativeRobot, inputs: _Inputs, warm_start: bool) -> TrackingResult:
    D, n = robot.dof, robot.n_ee
    return TrackingResult(
        path=inputs.path,
        relative=inputs.relative,
        x0=inputs.x0,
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
        algorithm=inputs.algorithm,
        seed=inputs.seed,
        settings=inputs.settings.to_dict(),
        objective=inputs.objective.to_dict(),
        model=robot.spec,
        warm_start=warm_start,
        goals=None if inputs.goals is None else inputs.goals.summary(),
        _robot=robot,
    )


def _run(
    robot: CooperativeRobot,
    inputs: _Inputs,
    result: TrackingResult,
    writer: ResultWriter | None,
    *,
    progress: bool,
    warm_start: bool,
    on_point: Callable[[int, IKSolution], None] | None,
) -> None:
    """Solve the points ``result`` lacks, chunk by chunk, adding them to it (and to the folder)."""
    solver, path, goals = inputs.solver, inputs.path, inputs.goals
    M = path.shape[0]
    seeds = solver.point_seeds(inputs.seed, M)
    lower, upper = robot.bounds
    k = result.completed
    # a slightly infeasible solution (strict_bounds off) must not make the next x_prev invalid
    x_prev = np.clip(result.x[-1], lower, upper) if k else inputs.x0
    bar = None
    # a held object that is a collision body moves its collision row at every point: one point per call
    batched = solver.batched and not (goals is not None and goals.moves_object)
    chunk = FIRST_CHUNK if batched else 1
    try:  # from here on the folder is locked: every way out must reach the finally that unlocks it
        warm_up(robot, inputs.algorithm, goals)  # so the first point's time is solving, not compiling
        bar = _progress(M, k, inputs.algorithm, progress)
        while k < M:
            stop = min(M, k + chunk)
            begin = time.perf_counter()
            solved = solver.track(
                robot,
                path[k:stop],
                relative_at(inputs.relative, k, stop),
                x_prev,
                inputs.objective,
                inputs.settings,
                seeds[k:stop],
                warm_start=warm_start,
                goals=None if goals is None else goals.part(k, stop),
            )
            if batched and time.perf_counter() - begin < 0.25 * CHECKPOINT_INTERVAL:
                chunk *= 2  # compiled solvers: fewer, longer calls, so per-call costs stay small
            if goals is not None:  # measured here, whatever solved the points: a point off its goals is not found
                part = goals.part(k, stop)
                solved.orientation_errors, solved.clearance = part.measure(robot, solved.x)
                solved.found &= part.met(solved.orientation_errors, solved.clearance, inputs.objective.angle_tolerance)
            positions = solved.positions if solved.positions is not None else robot.positions(solved.x)
            result.add_points(solved, positions, lower, upper)
            if writer is not None:
                writer.append(result, k, stop, final=stop == M)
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
            writer.finish(result, done=k >= M)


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
