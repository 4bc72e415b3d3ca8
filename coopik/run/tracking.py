"""Cooperative path tracking (the paper's Fig. 4): :func:`track_path`, and :func:`track_object` for a held object.

Both bind the problem (:func:`coopik.run.problem.bind`) and track it
(:meth:`~coopik.run.problem.Problem.track`; the machinery is :mod:`coopik.run.tracker`). The
results and their folder live in :mod:`coopik.run.result` (:class:`TrackingResult`),
:mod:`coopik.run.result_files` (the rows and their checksums) and :mod:`coopik.run.checkpoint`
(the lock, the checkpoints, the resume checks).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path

import numpy as np

from coopik.exceptions import InputError
from coopik.model.robot import CooperativeRobot
from coopik.poses import ObjectPoses, as_grasps, master_and_relative
from coopik.problem.paper_objective import ProblemSettings
from coopik.run.problem import bind
from coopik.run.result import TrackingResult
from coopik.solvers import DEFAULT_ALGORITHM, IKSolution

__all__ = ["track_path", "track_object"]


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
    max_step: Mapping[str, float] | bool | None = None,
    planner: str = "multistart",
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
        max_step: the largest step a joint may take between consecutive points, per kind
            (``angle`` [rad], ``length`` [m]) or joint name, over
            :data:`coopik.run.continuity.DEFAULT_MAX_STEP` (None: the defaults; False: no check).
            A point reached only by a larger step is a jump: not found, and reported.
        planner: ``multistart`` (default: when tracking would jump, other first points are
            tried and the motion that runs longest without a jump is kept; compiled solvers) or
            ``greedy`` (point by point from x0 only).
        object_positions: (M, 3) [m] the held object's origin at each point (with ``object_shape``).
        object_shape: the held object's shape (a box, cylinder or mesh :class:`coopik.Obstacle`
            placed in the object's frame), a collision body at each point's pose, checked against
            the obstacles and the links but the grippers (:func:`track_object` passes the poses).

    Returns:
        The tracked path. A point that misses the tolerance, its goals or continuity is kept and
        reported in ``result.found`` / ``result.failed`` (``result.jumps`` for the jumps);
        tracking goes on from it. After ``resume``,
        ``result.dropped`` counts the saved points that were torn or inconsistent and were
        solved again (a :class:`ResultsWarning` says which row was bad).

    Raises:
        InputError: a bad path, relative vector or x0, an unreachable target, or both
            ``resume`` and ``overwrite``.
        ResultsError: ``out`` is being written by another run, holds a run and neither
            ``resume`` nor ``overwrite`` is given, or holds a run that this one cannot resume.
    """
    problem = bind(
        robot,
        algorithm=algorithm,
        settings=settings,
        objective=objective,
        orientation=orientation,
        collision=collision,
        obstacles=obstacles,
        object_shape=object_shape,
        max_step=max_step,
    )
    return problem.track(
        path,
        relative,
        x0,
        rng=rng,
        progress=progress,
        warm_start=warm_start,
        out=out,
        resume=resume,
        overwrite=overwrite,
        on_point=on_point,
        object_rotations=object_rotations,
        object_positions=object_positions,
        planner=planner,
    )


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
