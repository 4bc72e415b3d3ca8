"""The population objective with orientation goals and collision avoidance, over a whole population.

The paper's f'(x) (:mod:`coopik.problem.paper_objective`, eqs. 11-18) plus two terms, for G axis goals (tool
axis ``a_g`` of end-effector ``e_g`` along the world direction ``d_g``, weight ``w_g``
[m/rad]) and a least distance ``c`` [m] between the checked collision objects:

    f_goal(x) = f'(x) + alpha * sum_g | w_g d_g - R_e_g(x) w_g a_g |  +  delta * s(x)
    s(x)      = max(0, c - d_min(x))                                          [m]

The chord ``|d_g - R a_g|`` = 2 sin(theta_g / 2) is the axis goal's error, a norm like the
position errors e_k, so with alpha > beta the goal is met exactly, as the positions are.
``delta * s`` is an exact (l1) penalty rather than a quadratic one: a quadratic penalty always
trades a small violation for a little less position error or motion, whereas ``delta``
(1000 by default) is far above anything the position and motion terms gain per metre of
clearance near a solution (alpha times the end-effectors' lever, about 1.5 per metre), so the
minimiser keeps the clearance whenever it can. ``d_min`` comes from the compiled clearance of
:mod:`coopik.model.collision.clearance`, placed by the same FK pass as the end effectors.

:class:`GoalProblem` has the interface of :class:`~coopik.problem.paper_objective.CooperativeIKProblem`, so
:func:`coopik.optimizers.minimize` runs it on the compiled drivers (its :class:`GoalKernel` is
registered), and it holds the same target layout as the local solver's kernel
(:func:`coopik.solvers.lm_loops.local_residual`): rows 0..n_ee-1 the position targets, rows
n_ee.. the weighted directions ``w_g d_g``, with the weighted tool axes ``w_g a_g``.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
from numba import njit

from coopik.exceptions import InputError, SettingsError
from coopik.model.collision.clearance import closest_pair, place_objects
from coopik.model.collision.model import CollisionArrays
from coopik.model.kinematics.compiled import LANES, block_buffers, block_placements, frame_position, frame_rotation
from coopik.model.robot import CooperativeRobot
from coopik.optimizers.objective import register_objective
from coopik.problem.paper_objective import (
    CooperativeIKProblem,
    CooperativeKernel,
    ProblemSettings,
    _fprime,
    _position_term,
    _vector,
    relative_array,
    stop_test,
)

if TYPE_CHECKING:
    from coopik.goals.resolved import Goals

__all__ = ["GoalKernel", "GoalProblem", "evaluate_goals", "goals_finished"]


class GoalKernel(NamedTuple):
    """What the compiled goal objective reads: the paper's kernel, the axis goals and the collision model.

    Registered with :func:`coopik.optimizers.objective.register_objective`. Auxiliary values per
    individual: n_ee position errors [m], G chord errors ``|d_g - R a_g|`` (unweighted), then,
    with collision pairs, the clearance shortfall ``s`` [m].
    """

    base: CooperativeKernel  # the paper's objective: position targets (n_ee, 3), x_prev, bounds, weights, stop rule
    goal_frames: np.ndarray  # (G,) int64 the end-effector of each axis goal
    goal_axes: np.ndarray  # (G, 3) weighted tool axes w_g a_g in the end-effector frames [m/rad]
    directions: np.ndarray  # (G, 3) weighted world directions w_g d_g [m/rad]
    weights: np.ndarray  # (G,) w_g [m/rad]
    chord_tolerances: np.ndarray  # (G,) each goal's chord below which its target holds (Goals.chord_tolerances)
    obj_ints: np.ndarray  # (n_obj, 2) int64 collision objects' kind and node (CollisionArrays)
    obj_reals: np.ndarray  # (n_obj, 15) collision objects' rows in their nodes' frames [m]
    pairs: np.ndarray  # (n_pairs, 2) int64 the checked pairs (none: no collision term)
    clearance: float  # [m] the least distance asked for (-inf: off)


@njit(cache=True, nogil=True)
def evaluate_goals(X, kernel, f_out, e_out):
    """f_goal(X) into ``f_out`` (N,) and the auxiliary values into ``e_out`` (N, n_ee + G [+ 1])."""
    base = kernel.base
    ji, jf, fi, ff = base.tree
    N, n_ee, G = X.shape[0], fi.shape[0], kernel.goal_frames.shape[0]
    collide = kernel.pairs.shape[0] > 0
    # positions alone skip the spin joints' rotations, as the paper's kernel does (same numbers)
    positions_only = G == 0 and not collide
    R, P, c, s = block_buffers(ji.shape[0])
    Rf = np.empty((3, 3))
    n_obj = kernel.obj_ints.shape[0]
    world, spheres = np.empty((n_obj, 15)), np.empty((n_obj, 5))
    lower, witness, scratch = np.empty(kernel.pairs.shape[0]), np.empty(9), np.empty(9)
    kinds = kernel.obj_ints[:, 0]
    hint = -1  # neighbours in a population often share their closest pair
    for n0 in range(0, N, LANES):
        count = min(LANES, N - n0)
        block_placements(X, n0, count, ji, jf, positions_only, R, P, c, s)
        for lane in range(count):
            n = n0 + lane
            total = 0.0
            for k in range(n_ee):
                px, py, pz = frame_position(k, lane, fi, ff, R, P)
                e_out[n, k], term = _position_term(base.targets, k, px, py, pz, base.squared)
                total += term
            for g in range(G):
                frame_rotation(kernel.goal_frames[g], lane, fi, ff, R, Rf)
                a = kernel.goal_axes[g]
                ax = Rf[0, 0] * a[0] + Rf[0, 1] * a[1] + Rf[0, 2] * a[2]
                ay = Rf[1, 0] * a[0] + Rf[1, 1] * a[1] + Rf[1, 2] * a[2]
                az = Rf[2, 0] * a[0] + Rf[2, 1] * a[1] + Rf[2, 2] * a[2]
                chord, term = _position_term(kernel.directions, g, ax, ay, az, base.squared)
                e_out[n, n_ee + g] = chord / kernel.weights[g]
                total += term
            f = _fprime(X, n, total, base)
            if collide:
                place_objects(lane, kernel.obj_ints, kernel.obj_reals, R, P, world)
                # only a pair closer than the clearance counts: the search stops at it
                d, i = closest_pair(
                    kinds, world, spheres, kernel.pairs, lower, witness, scratch, hint, kernel.clearance
                )
                if i >= 0:
                    hint = i
                shortfall = max(0.0, kernel.clearance - d)
                e_out[n, n_ee + G] = shortfall
                f += base.delta * shortfall
            f_out[n] = f


@njit(cache=True, nogil=True)
def goals_finished(best_x, best_f, best_e, kernel):
    """The paper's stop test on the positions, every chord below its tolerance and no clearance shortfall."""
    base = kernel.base
    n_ee, G = base.targets.shape[0], kernel.goal_frames.shape[0]
    if not stop_test(best_x, best_f, best_e[:n_ee], base.lower, base.upper, base.tolerance, base.rule, base.strict):
        return False
    for g in range(G):
        if not best_e[n_ee + g] < kernel.chord_tolerances[g]:
            return False
    if kernel.pairs.shape[0] > 0 and not best_e[n_ee + G] <= 0.0:
        return False
    return True


@njit(cache=True, nogil=True)
def _goal_error_count(kernel):
    # n_ee position errors, G chords, and the shortfall when there are pairs to check
    extra = 1 if kernel.pairs.shape[0] > 0 else 0
    return kernel.base.targets.shape[0] + kernel.goal_frames.shape[0] + extra


register_objective(GoalKernel, evaluate_goals, goals_finished, _goal_error_count)

_NO_COLLISION = CollisionArrays(np.zeros((0, 2), dtype=np.int64), np.zeros((0, 15)), np.zeros((0, 2), dtype=np.int64))


class GoalProblem(CooperativeIKProblem):
    """f_goal(X) for one path point: positions, axis goals and clearance (see the module).

    The interface of :class:`~coopik.problem.paper_objective.CooperativeIKProblem` (``kernel``, ``dof``,
    ``bounds``, ``evaluate``, ``finished``, ``is_solution``, ...); ``evaluate`` returns the
    auxiliary values of :class:`GoalKernel`, whose first n_ee columns are the position errors.
    Compiled kinematics only.
    """

    def __init__(
        self,
        robot: CooperativeRobot,
        targets: np.ndarray,
        x_prev: np.ndarray,
        settings: ProblemSettings | None = None,
        goal_frames: np.ndarray | None = None,
        goal_axes: np.ndarray | None = None,
        collision: CollisionArrays | None = None,
        clearance: float = -math.inf,
        chord_tolerances: np.ndarray | None = None,
    ):
        """Set up the objective.

        Args:
            robot: the cooperative robot, with compiled kinematics.
            targets: (n_ee + G, 3): the position targets p_k* [m] (master first), then the
                weighted world directions ``w_g d_g`` of the axis goals.
            x_prev: (D,) previous configuration.
            settings: weights, tolerances and stop rule (None: the paper's); the chords'
                tolerance is ``settings.angle_tolerance`` [rad].
            goal_frames: (G,) the end-effector of each axis goal (None: no goals).
            goal_axes: (G, 3) the weighted tool axes ``w_g a_g`` in the end-effector frames.
            collision: the collision model's packed arrays, or None (no collision term).
            clearance: [m] the least distance every checked pair keeps (-inf: off).
            chord_tolerances: (G,) the chord below which each goal holds (None: the chord of
                ``settings.angle_tolerance`` for every goal; see
                :meth:`coopik.goals.Goals.chord_tolerances`).

        Raises:
            SettingsError: a robot without compiled kinematics, or settings that are not a
                :class:`ProblemSettings`.
            InputError: wrong shapes, non-finite values, zero-weight goals, or x_prev outside
                the bounds.
        """
        if robot.tree_arrays is None:
            raise SettingsError(
                "orientation goals and collision avoidance in the population objective need the compiled "
                "kinematics; this robot runs on the Pinocchio backend",
                field="kinematics",
            )
        n_ee = robot.n_ee
        frames = np.zeros(0, dtype=np.int64) if goal_frames is None else np.asarray(goal_frames, dtype=np.int64)
        if frames.ndim != 1 or np.any((frames < 0) | (frames >= n_ee)):
            raise InputError(
                f"goal_frames must be end-effector indices in [0, {n_ee}), got {frames.tolist()}", name="goal_frames"
            )
        G = frames.shape[0]
        rows = _vector(targets, (n_ee + G, 3), f"targets ({n_ee} positions, then {G} weighted directions)")
        axes = _vector(np.zeros((0, 3)) if goal_axes is None else goal_axes, (G, 3), "goal_axes")
        weights = np.linalg.norm(axes, axis=1)
        if np.any(weights <= 0.0):
            raise InputError(f"goal_axes must be nonzero (weighted unit axes), got {axes.tolist()}", name="goal_axes")
        super().__init__(robot, rows[0], rows[1:n_ee] - rows[0], x_prev, settings)
        # the position rows exactly as given (target + (rows - target) may round differently)
        self.targets = np.ascontiguousarray(rows[:n_ee])
        self._data = self._data._replace(targets=self.targets)
        arrays = _NO_COLLISION if collision is None else CollisionArrays(*collision)
        self.goal_frames, self.goal_axes, self.directions = frames, axes, np.ascontiguousarray(rows[n_ee:])
        self.collision = None if collision is None or arrays.pairs.shape[0] == 0 else arrays
        self.clearance = float(clearance)
        self._goal = GoalKernel(
            base=self._data,
            goal_frames=np.ascontiguousarray(frames),
            goal_axes=axes,
            directions=self.directions,
            weights=np.ascontiguousarray(weights),
            chord_tolerances=np.ascontiguousarray(
                np.full(G, 2.0 * math.sin(0.5 * min(self.settings.angle_tolerance, math.pi)))
                if chord_tolerances is None
                else np.broadcast_to(np.asarray(chord_tolerances, dtype=float), (G,))
            ),
            obj_ints=np.ascontiguousarray(arrays.obj_ints, dtype=np.int64),
            obj_reals=np.ascontiguousarray(arrays.obj_reals, dtype=np.float64),
            pairs=np.ascontiguousarray(arrays.pairs, dtype=np.int64),
            clearance=self.clearance,
        )

    @classmethod
    def from_goals(
        cls,
        robot: CooperativeRobot,
        target: np.ndarray,
        relative: np.ndarray,
        x_prev: np.ndarray,
        settings: ProblemSettings | None,
        goals: Goals,
    ) -> GoalProblem:
        """The problem of one path point of ``goals`` (a one-point :class:`~coopik.goals.Goals`).

        The position targets are ``target`` and ``target + relative``, as
        :class:`~coopik.problem.paper_objective.CooperativeIKProblem` builds them.
        """
        target = _vector(target, (3,), "target")
        positions = np.vstack([target, target + relative_array(relative, robot.n_ee)])
        return cls(
            robot,
            np.vstack([positions, goals.goal_rows(0)]),
            x_prev,
            settings,
            goals.frames,
            goals.axes * goals.weights[:, None],
            goals.collision_arrays(0),
            goals.clearance,
            goals.chord_tolerances((settings or ProblemSettings()).angle_tolerance),
        )

    @property
    def kernel(self) -> GoalKernel:  # type: ignore[override]  # the goal kernel extends the paper's, and its registered objective reads it
        """The data of the compiled goal objective."""
        return self._goal

    def evaluate(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """f_goal(X) (N,) and the auxiliary values (N, n_ee + G [+ 1]): position errors [m], chords, shortfall [m]."""
        X = self.robot.check_population(X)
        f = np.empty(X.shape[0])
        e = np.empty((X.shape[0], int(_goal_error_count(self._goal))))
        evaluate_goals(X, self._goal, f, e)
        return f, e

    def errors(self, X: np.ndarray) -> np.ndarray:
        """The position errors e_k (N, n_ee) [m]."""
        return self.evaluate(X)[1][:, : self.robot.n_ee]

    def finished(self, x_best: np.ndarray, f_best: float, e_best: np.ndarray) -> bool:
        """The stop test (the compiled drivers' :func:`goals_finished`) on a point, its f and auxiliary values."""
        return bool(
            goals_finished(
                np.asarray(x_best, dtype=np.float64), float(f_best), np.asarray(e_best, dtype=np.float64), self._goal
            )
        )
