"""Timing a tracked path within the model's limits: :func:`retime` gives a :class:`TimedMotion` (TOPP-RA).

The solved points x(0) ... x(M-1) are joined by one cubic spline in x (toppra's
``SplineInterpolator``, not-a-knot ends) over one path parameter ``s`` shared by every robot, so
they stay coordinated. ``s`` is the time each segment would take with every joint at its
velocity limit, ``s(k+1) - s(k) = max_j |x_j(k+1) - x_j(k)| / v_max_j`` [s], so equal steps of
``s`` ask equally much of the joints; a point equal to the one before it is the same knot.

TOPP-RA (``toppra.algorithm.TOPPRA``) then finds the fastest time law s(t) from rest to rest
under toppra's ``JointAccelerationConstraint`` (``|x_ddot_j| <= a_max_j``) and a first-order
constraint of coopik's own (a toppra ``LinearConstraint`` giving only bounds on ``s_dot^2``) for
the speeds, limits from :mod:`coopik.motion.limits`, on :data:`SUBDIVISIONS` gridpoints per segment
with every solved point among them. The speed bound is toppra's ``JointVelocityConstraint``
(``|x_j'(s)| s_dot <= v_max_j``) taken at each gridpoint and at the midpoints on either side,
the largest ``|x_j'|`` of the three counting, so that the limits hold between gridpoints too,
where ``s_dot`` and ``x'(s)`` both change (toppra's own holds them at the gridpoints only, and
this one includes it). A cap on the master end-effector's (the held object's) speed [m/s] joins
it: with ``dp/ds = J(x(s)) x'(s)`` the master's Cartesian velocity per unit ``s`` from its
Jacobian, ``s_dot <= object_speed / |dp/ds|``, at the same three places.

Between gridpoints the path acceleration is constant (toppra's ``ParametrizeConstAccel``, evaluated
here on arrays): the motion passes each solved point at a gridpoint's time exactly. The
acceleration limits are kept at the gridpoints; between them a joint's acceleration follows
``x''(s) s_dot^2 + x'(s) s_ddot`` and may drift slightly past its bound (the tests measure it).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from coopik.exceptions import CoopikError, InputError
from coopik.motion.limits import Limits, joint_limits
from coopik.motion.trajectory import OBJECT_SPEED, TimedMotion
from coopik.run.result import TrackingResult  # at run time: the API reference links retime's argument to it

__all__ = ["retime", "SUBDIVISIONS", "STANDING"]

# gridpoints per segment between solved points: toppra keeps the limits at gridpoints, and its
# cost grows with their count (2: the paper's 200-point circle in a few hundredths of a second)
SUBDIVISIONS = 2
STANDING = "standing"  # a segment between two equal points: nothing moves, nothing limits
_SLOW = 1e-12  # below this a speed per unit s is none: it puts no bound on s_dot


def _knots(result: TrackingResult, velocity: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The distinct solved points, their path parameter s [s], and each solved point's knot index."""
    if result.completed < result.n_points:
        raise InputError(
            f"the run holds {result.completed} of its {result.n_points} points; time a complete run (resume it first)",
            name="result",
        )
    x = np.asarray(result.x, dtype=float)
    step = np.abs(np.diff(x, axis=0)) / velocity if x.shape[0] > 1 else np.zeros((0, x.shape[1]))
    ds = step.max(axis=1) if step.size else np.zeros(0)
    if not ds.size or not np.any(ds > 0):
        raise InputError("the path has zero length: every solved point is the same configuration", name="result")
    moves = ds > 0
    knot_of_point = np.concatenate([[0], np.cumsum(moves)])
    return x[np.concatenate([[True], moves])], np.concatenate([[0.0], np.cumsum(ds[moves])]), knot_of_point


def _master_speed(robot, path, grid: np.ndarray) -> np.ndarray:
    """``|dp/ds|`` of the master end-effector at ``grid`` [m per unit s]."""
    _, _, jac = robot.jacobians(np.ascontiguousarray(path(grid)))
    return np.linalg.norm(np.einsum("nij,nj->ni", jac[:, 0, :3, :], path(grid, 1)), axis=1)


def _worst_nearby(values: np.ndarray) -> np.ndarray:
    """Per gridpoint, the largest of ``values`` at it and at the midpoints on either side (values on the half grid)."""
    mids = values[1::2]
    return np.maximum.reduce([values[0::2], np.append(mids, 0.0), np.insert(mids, 0, 0.0)])


def _speed_bounds(robot, v_max: np.ndarray, object_speed: float | None):
    """A toppra first-order constraint: joint speeds and the master's speed kept at and between gridpoints.

    Per gridpoint, the largest ``|x_j'| / v_max_j`` (and ``|dp/ds| / object_speed``) at the
    gridpoint and at the midpoints on either side bounds ``s_dot`` (see the module's notes).
    """
    from toppra.constraint import LinearConstraint

    class SpeedBounds(LinearConstraint):
        """``s_dot^2 <= 1 / max(|x_j'| / v_max_j, |dp/ds| / object_speed)^2``: a bound on ``x = s_dot^2`` alone."""

        def __init__(self):
            super().__init__()
            self.dof = robot.dof
            self.cap: np.ndarray | None = None  # [s_dot] the master's bound at each gridpoint, for the report

        def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
            grid = np.asarray(gridpoints, dtype=float)
            halves = np.empty(2 * grid.size - 1)
            halves[0::2], halves[1::2] = grid, 0.5 * (grid[:-1] + grid[1:])
            demand = _worst_nearby((np.abs(path(halves, 1)) / v_max).max(axis=1))  # [1 / s_dot]
            if object_speed is not None:
                master = _worst_nearby(_master_speed(robot, path, halves)) / object_speed
                self.cap = 1.0 / np.maximum(master, _SLOW)
                demand = np.maximum(demand, master)
            xbound = np.column_stack([np.zeros(grid.size), 1.0 / np.maximum(demand, _SLOW) ** 2])
            return None, None, None, None, None, None, xbound

    return SpeedBounds()


def _time_law(grid: np.ndarray, sd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Gridpoint times [s] and the constant path acceleration of each interval (toppra's ConstAccel law)."""
    ds = np.diff(grid)
    dt = 2.0 * ds / (sd[:-1] + sd[1:])
    return np.concatenate([[0.0], np.cumsum(dt)]), (sd[1:] ** 2 - sd[:-1] ** 2) / (2.0 * ds)


def _sample(path, grid, times, sd, sdd, t: np.ndarray):
    """Path positions, velocities and accelerations at times ``t`` (exact at the gridpoints' times)."""
    i = np.clip(np.searchsorted(times, t, side="right") - 1, 0, grid.size - 1)
    u = np.append(sdd, sdd[-1])[i]  # at the end: the last interval's deceleration (its left limit)
    dt = t - times[i]
    s = np.minimum(grid[i] + sd[i] * dt + 0.5 * u * dt**2, grid[-1])
    v = sd[i] + u * dt
    d1 = path(s, 1)
    return path(s), d1 * v[:, None], path(s, 2) * (v**2)[:, None] + d1 * u[:, None]


def _limiting(path, grid, sd, sdd, limits: Limits, names: list[str], cap: np.ndarray | None) -> list[str]:
    """Per segment between knots: the constraint nearest its bound at the segment's gridpoints."""
    d1, d2 = path(grid, 1), path(grid, 2)
    u = np.append(sdd, sdd[-1])
    columns = [
        np.abs(d1 * sd[:, None]) / limits.velocity,
        np.abs(d1 * u[:, None] + d2 * (sd**2)[:, None]) / limits.acceleration,
    ]
    labels = [f"{n}.velocity" for n in names] + [f"{n}.acceleration" for n in names]
    if cap is not None:
        columns.append((sd / cap)[:, None])
        labels.append(OBJECT_SPEED)
    ratios = np.concatenate(columns, axis=1)
    segments = (grid.size - 1) // SUBDIVISIONS
    return [
        labels[int(np.argmax(ratios[k * SUBDIVISIONS : (k + 1) * SUBDIVISIONS + 1].max(axis=0)))]
        for k in range(segments)
    ]


def retime(
    result: TrackingResult,
    *,
    object_speed: float | None = None,
    acceleration: float | Mapping[str, float] | None = None,
    rate: float = 100.0,
    velocity: Mapping[str, float] | None = None,
) -> TimedMotion:
    """The fastest motion through a tracked path's solved points within the joints' limits (TOPP-RA).

    Args:
        result: a complete tracked path (its robot comes from
            :meth:`~coopik.run.result.TrackingResult.robot`).
        object_speed: [m/s] a cap on the master end-effector's (the held object's) speed; None: none.
        acceleration: [m/s^2 or rad/s^2] one limit for every joint without its own, or ``name ->
            limit`` with an optional ``"default"`` (see :mod:`coopik.motion.limits`).
        rate: [Hz] the sampling rate of the result's samples (every solved point is sampled too).
        velocity: ``name -> limit`` [m/s or rad/s] replacing the model's velocity limits.

    Returns:
        The motion from rest at the first point to rest at the last.

    Raises:
        InputError: a partial run, a path of zero length, or a bad limit, cap or rate.
    """
    import toppra as ta
    import toppra.algorithm as algo
    import toppra.constraint as constraint
    from threadpoolctl import threadpool_limits

    if not (np.isfinite(rate) and rate > 0):
        raise InputError(f"rate must be a positive number of samples per second [Hz], got {rate!r}", name="rate")
    if object_speed is not None and not (np.isfinite(object_speed) and object_speed > 0):
        raise InputError(f"object_speed must be a positive speed [m/s], got {object_speed!r}", name="object_speed")
    robot = result.robot()
    limits = joint_limits(robot, velocity, acceleration)
    # the spline's banded solve and toppra's per-gridpoint products are small: waking BLAS
    # threads for them costs more than they save (two to five times the wall time on two busy
    # cores, measured with benchmarks/bench_timing.py)
    with threadpool_limits(limits=1, user_api="blas"):
        points, s, knot_of_point = _knots(result, limits.velocity)
        steps = s[:-1, None] + np.diff(s)[:, None] * (np.arange(SUBDIVISIONS) / SUBDIVISIONS)
        grid = np.append(steps.ravel(), s[-1])  # the knots are every SUBDIVISIONS-th gridpoint, exactly
        names = list(robot.joint_names)
        path = ta.SplineInterpolator(s, points)
        speeds = _speed_bounds(robot, limits.velocity, object_speed)
        constraints = [constraint.JointAccelerationConstraint(limits.acceleration), speeds]
        solver = algo.TOPPRA(constraints, path, gridpoints=grid, parametrizer="ParametrizeConstAccel")
        _, sd, _ = solver.compute_parameterization(0.0, 0.0)
        if sd is None or not np.all(np.isfinite(sd)):
            raise CoopikError(f"TOPP-RA found no time law for this path ({solver.problem_data.return_code})")
        sd = np.maximum(sd, 0.0)
        times, sdd = _time_law(grid, sd)
        knot_times = times[::SUBDIVISIONS]
        ticks = np.arange(0.0, times[-1], 1.0 / rate)
        # a tick within a microsecond of a point's time would be a near-duplicate sample
        after = np.clip(np.searchsorted(knot_times, ticks), 1, knot_times.size - 1)
        near = np.minimum(np.abs(ticks - knot_times[after - 1]), np.abs(knot_times[after] - ticks)) < 1e-6
        t = np.union1d(ticks[~near], knot_times)
        q, qd, qdd = _sample(path, grid, times, sd, sdd, t)
        limiting = _limiting(path, grid, sd, sdd, limits, names, speeds.cap)
        # a solved point equal to the one before shares its knot: nothing moves between them
        per_point = [limiting[a] if b > a else STANDING for a, b in zip(knot_of_point[:-1], knot_of_point[1:])]
    return TimedMotion(
        t, q, qd, qdd, names, knot_times[knot_of_point], per_point, limits, object_speed, float(rate), robot.angular
    )
