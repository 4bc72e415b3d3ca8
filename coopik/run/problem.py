"""One bound cooperative IK problem: :class:`Problem`, built once by :func:`bind`, solved many times.

Binding resolves, once, everything a solve needs besides its targets: the solver and its
checked settings, the objective with its tolerances, the orientation targets and the collision
avoidance (with the collision model), and the largest step each joint may take between path
points. :meth:`Problem.solve` (one point), :meth:`Problem.solve_many` (a batch) and
:meth:`Problem.track` (a path) then only check their inputs and solve, and one
:meth:`Problem.judge` decides whether a point is found: position, angle, clearance, bounds and
continuity. ``coopik.solve_ik``, ``track_path``, ``track_object`` and ``solve_many`` bind and
call; :func:`bound` keeps the last few problems, so repeated ``solve_ik`` calls with equal
arguments bind once.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable, Mapping
from dataclasses import dataclass, fields, is_dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from coopik.exceptions import InputError
from coopik.goals import Goals, resolve_goals
from coopik.goals.settings import as_orientations
from coopik.model.robot import CooperativeRobot
from coopik.problem.paper_objective import ProblemSettings
from coopik.run.checks import check_reach, check_target, is_plain, resolve_objective
from coopik.run.continuity import StepLimits, find_jumps, step_limits
from coopik.run.tracker import PLANNERS, run_tracking
from coopik.solvers import DEFAULT_ALGORITHM, IKSolution, SolvedPoints, Solver, get_solver

if TYPE_CHECKING:
    from coopik.run.batch import BatchResult
    from coopik.run.result import TrackingResult

__all__ = ["Problem", "bind", "bound", "PLANNERS"]


@dataclass(frozen=True, eq=False)
class Problem:
    """A cooperative IK problem with everything but its targets resolved; build it with :func:`bind`."""

    robot: CooperativeRobot  # the team
    algorithm: str  # a name of coopik.algorithms()
    solver: Solver  # that algorithm's solver
    settings: Any  # its settings, checked
    objective: ProblemSettings  # tolerances and the paper objective's settings, resolved for the solver
    orientation: Any = None  # the orientation targets as given (one per end-effector, None: free), or None
    collision: Any = None  # the collision avoidance as given (CollisionSettings, mapping, True), or None: off
    obstacles: Any = None  # shapes fixed in the world (coopik.Obstacle or task-file mappings), or None
    object_shape: Any = None  # the held object's shape in its frame, a collision body (None: none)
    goals: Goals | None = None  # the goals of one point (None: positions only)
    steps: StepLimits | None = None  # the largest step of each joint between path points (None: not checked)

    @property
    def tolerance(self) -> float:
        """[m] the position tolerance."""
        return float(self.objective.tolerance)  # type: ignore[arg-type]  # bind resolves the tolerance

    @property
    def angle_tolerance(self) -> float:
        """[rad] the orientation targets' tolerance."""
        return float(self.objective.angle_tolerance)

    def path_goals(
        self, points: int, object_rotations: np.ndarray | None = None, object_positions: np.ndarray | None = None
    ) -> Goals | None:
        """The goals of a path of ``points`` points (a held object's frame and shape follow its poses)."""
        if self.goals is None:
            return None
        if points == 1 and object_rotations is None and not self.goals.held:
            return self.goals
        return resolve_goals(
            self.robot,
            self.orientation,
            self.collision,
            points,
            object_rotations,
            obstacles=self.obstacles,
            object_shape=self.object_shape,
            object_positions=object_positions,
            algorithm=self.algorithm,
        )

    def judge(
        self,
        solved: SolvedPoints,
        goals: Goals | None,
        before: np.ndarray | None,
    ) -> None:
        """Decide, in place, which of ``solved``'s consecutive points are found.

        A point is found when every end-effector error meets the tolerance inside the bounds
        (the solver's own verdict), every orientation error the angle tolerance and the
        clearance the asked one (measured here, whatever solved the point), and it is reached
        from the point before without a jump (:mod:`coopik.run.continuity`).

        Args:
            solved: K consecutive solved points; their ``found`` is updated, their
                ``orientation_errors``/``clearance`` measured and ``jump_joint``/``jump_step`` set.
            goals: the K points' goals, or None.
            before: (D,) the solved point before ``solved.x[0]``, or None for the path's first point.
        """
        if goals is not None:
            solved.orientation_errors, solved.clearance = goals.measure(self.robot, solved.x)
            solved.found &= goals.met(solved.orientation_errors, solved.clearance, self.angle_tolerance)
        if self.steps is not None:
            jumps = find_jumps(solved.x, before, self.steps.allowed)
            solved.jump_joint, solved.jump_step = jumps.joint, jumps.step
            solved.found &= ~jumps.mask

    def solve(
        self,
        target: np.ndarray,
        relative: np.ndarray,
        x_prev: np.ndarray,
        *,
        rng: np.random.Generator | int | None = 0,
        warm_start: bool = False,
    ) -> IKSolution:
        """Solve one point (see :func:`coopik.solve_ik` for the arguments and what is raised).

        One point has no point before it, so continuity is not judged here.
        """
        robot, solver = self.robot, self.solver
        if self.goals is not None and self.goals.held:
            raise InputError(
                "an orientation target with frame 'object' needs a held object: track it "
                "(coopik.track_object, track_path's object_rotations, or a task's object:), or use frame 'world'",
                name="orientation",
            )
        if is_plain(robot, target, relative, x_prev):
            # a compiled solver checks the values in its own call (and measures the goals); a wrong
            # one falls through to the checks below, which say what is wrong
            solution = solver.solve_checked(
                robot, target, relative, x_prev, self.objective, self.settings, rng, goals=self.goals
            )
            if solution is not None:
                return solution
        from coopik.goals.positions import relative_array

        target = check_target(target)
        relative = relative_array(relative, robot.n_ee)
        x_prev = robot.check_configuration(x_prev, "x_prev")
        targets = np.empty((robot.n_ee, 3))
        targets[0] = target
        targets[1:] = target + relative
        check_reach(robot, targets)
        if self.goals is None:
            return solver.solve(
                robot, target, relative, x_prev, self.objective, self.settings, rng, warm_start=warm_start
            )
        solution = solver.solve(
            robot, target, relative, x_prev, self.objective, self.settings, rng, warm_start=warm_start, goals=self.goals
        )
        self.goals.judge(robot, solution, self.angle_tolerance)
        return solution

    def solve_many(
        self,
        targets: np.ndarray,
        relative: np.ndarray,
        x_prev: np.ndarray,
        *,
        rng: np.random.Generator | int | None = 0,
        workers: int | None = None,
    ) -> BatchResult:
        """Solve N independent points in parallel (see :func:`coopik.solve_many`); positions only."""
        from coopik.run.batch import solve_many

        return solve_many(
            self.robot,
            targets,
            relative,
            x_prev,
            self.algorithm,
            self.settings,
            rng,
            objective=self.objective,
            workers=workers,
        )

    def track(
        self,
        path: np.ndarray,
        relative: np.ndarray,
        x0: np.ndarray,
        *,
        rng: np.random.Generator | int | None = 0,
        progress: bool = True,
        warm_start: bool = False,
        out: str | Path | None = None,
        resume: bool = False,
        overwrite: bool = False,
        on_point: Callable[[int, IKSolution], None] | None = None,
        object_rotations: np.ndarray | None = None,
        object_positions: np.ndarray | None = None,
        planner: str = "multistart",
    ) -> TrackingResult:
        """Track a master path (see :func:`coopik.track_path` for the arguments and what is raised).

        ``planner="multistart"`` (the default) plans the whole path: when point-by-point
        tracking would jump, the first point is solved again from other starts and the path
        tracked from each, and the start whose motion runs longest without a jump is kept
        (compiled solvers; a population algorithm tracks greedily). ``"greedy"`` tracks
        point by point from x0 only. Either way a jump that remains is reported, not hidden.
        """
        return run_tracking(
            self,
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


def bind(
    robot: CooperativeRobot,
    *,
    algorithm: str = DEFAULT_ALGORITHM,
    settings: Any = None,
    objective: ProblemSettings | None = None,
    orientation: Any = None,
    collision: Any = None,
    obstacles: Any = None,
    object_shape: Any = None,
    max_step: Mapping[str, float] | bool | None = None,
) -> Problem:
    """Bind a problem once: resolve the solver, settings, tolerances, goals and step limits.

    Args:
        robot: the cooperative robot.
        algorithm: a name from :func:`coopik.algorithms` (default ``hybrid``).
        settings: the algorithm's settings (its defaults when None; see :func:`coopik.make_settings`).
        objective: the tolerance (None: the solver's default) and the paper objective's settings.
        orientation: one :class:`~coopik.goals.Orientation` (or None: free) per end-effector, or None.
        collision: collision avoidance (:class:`~coopik.goals.CollisionSettings`, a mapping, True
            for the defaults, False: off, or None: on with the defaults where the model has
            collision geometry, off for the paper's population algorithms).
        obstacles: :class:`coopik.Obstacle` shapes fixed in the world, checked against every link.
        object_shape: the held object's shape in its frame (box, cylinder or mesh), a collision
            body at every tracked point's pose.
        max_step: the largest step between consecutive path points per kind (``angle`` [rad],
            ``length`` [m]) or joint name, over :data:`coopik.run.continuity.DEFAULT_MAX_STEP`;
            None for the defaults, False to check no continuity.

    Raises:
        SettingsError: an unknown algorithm, invalid settings or step limits.
        InputError: goals that do not fit the robot.
    """
    solver = get_solver(algorithm)  # unknown names fail before any work
    solver.check_robot(robot)
    settings = solver.check_settings(settings)
    objective = resolve_objective(objective, solver)
    targets = as_orientations(orientation, robot.n_ee)
    # directions in the object's frame and its shape follow its poses: they are resolved per path
    # (Problem.path_goals); checked here against an object that stands at the origin
    held = object_shape is not None or any(t is not None and t.frame == "object" for t in targets or [])
    goals = resolve_goals(
        robot,
        targets,
        collision,
        1,
        np.eye(3)[None] if held else None,
        obstacles=obstacles,
        object_shape=object_shape,
        object_positions=np.zeros((1, 3)) if held else None,
        algorithm=algorithm,
    )
    if goals is not None and held:
        goals = replace(goals, held=True)
    return Problem(
        robot=robot,
        algorithm=algorithm,
        solver=solver,
        settings=settings,
        objective=objective,
        orientation=orientation,
        collision=collision,
        obstacles=obstacles,
        object_shape=object_shape,
        goals=goals,
        steps=step_limits(robot, max_step),
    )


_BOUND: OrderedDict[tuple, Problem] = OrderedDict()
_BOUND_SIZE = 8  # problems kept: a script that alternates a few set-ups binds each once


def _key(value: Any) -> Any:
    """A hashable stand-in that is equal for equal arguments (None, numbers, strings, lists, dicts, dataclasses)."""
    # solve_ik builds the key on every call: the common types are told apart by type first
    kind = type(value)
    if kind in _SCALARS:
        return value
    if kind is list or kind is tuple:
        return tuple(v if type(v) in _SCALARS else _key(v) for v in value)
    names = _FIELDS.get(kind)
    if names is not None:  # a dataclass seen before
        return (kind.__name__, tuple(_key(getattr(value, name)) for name in names))
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, np.ndarray):
        return ("array", value.shape, value.tobytes())
    if isinstance(value, (list, tuple)):
        return tuple(_key(v) for v in value)
    if isinstance(value, Mapping):
        return tuple(sorted((str(k), _key(v)) for k, v in value.items()))
    if is_dataclass(value) and not isinstance(value, type):
        _FIELDS[kind] = tuple(f.name for f in fields(value))
        return _key(value)
    return ("id", id(value))  # anything else: only the same object binds the same problem


_SCALARS = frozenset({bool, int, float, str, type(None)})
_FIELDS: dict[type, tuple[str, ...]] = {}  # each dataclass's field names (dataclasses.fields costs microseconds)


def bound(
    robot: CooperativeRobot,
    algorithm: str,
    settings: Any,
    objective: Any,
    orientation: Any,
    collision: Any,
    obstacles: Any = None,
) -> Problem:
    """The problem :func:`bind` gives for these arguments, bound once and kept for equal ones."""
    if settings is None and objective is None and orientation is None and collision is None and obstacles is None:
        key: tuple[Any, ...] = (id(robot), algorithm)  # the common case: no key to build
    else:
        key = (id(robot), algorithm, _key(settings), _key(objective), _key(orientation), _key(collision))
        key += (_key(obstacles),)
    problem = _BOUND.get(key)
    if problem is not None and problem.robot is robot:
        _BOUND.move_to_end(key)
        return problem
    problem = bind(
        robot,
        algorithm=algorithm,
        settings=settings,
        objective=objective,
        orientation=orientation,
        collision=collision,
        obstacles=obstacles,
    )
    _BOUND[key] = problem
    if len(_BOUND) > _BOUND_SIZE:
        _BOUND.popitem(last=False)
    return problem
