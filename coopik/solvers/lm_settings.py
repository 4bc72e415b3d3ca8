"""``lm``'s settings and the data its kernels are given: the bounds, the restarts' ranges, the goals' rows.

Built per robot and settings and kept (building them costs more than a warm solve); the
solver is in :mod:`coopik.solvers.lm`, which takes them from here.
"""

from __future__ import annotations

import operator
from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING

import numpy as np

from coopik._core.caches import cache_for
from coopik.exceptions import SettingsError
from coopik.solvers.lm_kernels import LocalKernel

if TYPE_CHECKING:
    from coopik.goals.resolved import Goals
    from coopik.model.collision.model import CollisionArrays
    from coopik.model.robot import CooperativeRobot

__all__ = ["LMSettings", "LOCAL_TOLERANCE", "local_kernel", "goal_kernel", "goal_targets"]

LOCAL_TOLERANCE = 1e-9  # [m] lm's and hybrid's default tolerance: machine-level precision unless asked for less


@dataclass
class LMSettings:
    """Settings of the local solver (defaults measured on the youBot pair, three youBots and tiago_dual)."""

    max_iterations: int = 50  # reach steps per start before it counts as stalled
    refine_iterations: int = 10  # least-motion (null-space) steps after reaching
    restarts: int = 20  # starts after the first, when a start stalls
    near_restarts: int = 4  # how many restarts perturb x_prev (the rest are uniform in the bounds)
    near_scale: float = 0.05  # first perturbation's standard deviation, as a share of each range (doubled per restart)
    damping: float = 0.1  # c in the damping lam = mu c |r|^2 [1/m^2]
    margin: float = 1e-9  # [m or rad] every iterate stays this far inside the bounds
    unbounded_span: float = (
        2.0  # [m] restarts of an unbounded length (a planar base's x, y) spread over this around x_prev (angles: 2 pi)
    )

    def __post_init__(self):
        self.validate()

    def validate(self) -> None:
        """Raise :class:`SettingsError` for a value out of range (names the field)."""
        for name, low in (("max_iterations", 1), ("refine_iterations", 0), ("restarts", 0), ("near_restarts", 0)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
                raise SettingsError(f"'{name}' must be an integer >= {low}, got {value!r}")
        for name in ("near_scale", "damping", "margin", "unbounded_span"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value) or value < 0:
                raise SettingsError(f"'{name}' must be a finite number >= 0, got {value!r}")

    def to_dict(self) -> dict:
        """The settings as a plain dict (for summaries)."""
        return asdict(self)


def _box(robot, margin: float, unbounded_span: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(lower, upper, span) of the kernel: the bounds shrunk by the margin, and the restarts' ranges.

    Kept per robot and settings: rebuilding them costs more than a warm solve.
    """
    cache = cache_for(robot, "local_boxes")
    key = (float(margin), float(unbounded_span), robot.lower.tobytes(), robot.upper.tobytes())
    if key not in cache:
        shrink = np.minimum(margin, 0.25 * (robot.upper - robot.lower))
        lower, upper = robot.lower + shrink, robot.upper - shrink
        default = np.where(robot.angular, 2.0 * np.pi, unbounded_span)
        cache[key] = (lower, upper, np.where(np.isfinite(upper - lower), upper - lower, default))
    return cache[key]


def local_kernel(
    robot: CooperativeRobot, tolerance: float, settings: LMSettings, restarts: int | None = None
) -> LocalKernel:
    """The kernel data of ``settings`` for ``robot`` (bounds shrunk by the margin).

    Kept per robot, tolerance and settings values: a warm solve costs less than building it.
    """
    cache = cache_for(robot, "local_kernels")
    key = (float(tolerance), restarts) + _KERNEL_FIELDS(settings)
    kernel = cache.get(key)
    if kernel is None:
        kernel = cache[key] = _local_kernel(robot, tolerance, settings, restarts)
    return kernel


# the settings the kernel data is made of (hybrid's own fields do not enter it)
_KERNEL_FIELDS = operator.attrgetter(
    "max_iterations",
    "refine_iterations",
    "restarts",
    "near_restarts",
    "near_scale",
    "damping",
    "margin",
    "unbounded_span",
)


def _local_kernel(robot, tolerance: float, settings: LMSettings, restarts: int | None) -> LocalKernel:
    lower, upper, span = _box(robot, settings.margin, settings.unbounded_span)
    return LocalKernel(
        lower=lower,
        upper=upper,
        span=span,
        tolerance=float(tolerance),
        max_iterations=int(settings.max_iterations),
        refine_iterations=int(settings.refine_iterations),
        restarts=int(settings.restarts if restarts is None else restarts),
        near_restarts=int(settings.near_restarts),
        near_scale=float(settings.near_scale),
        damping=float(settings.damping),
        goal_frames=_NO_GOALS[0],
        goal_axes=_NO_GOALS[1],
        obj_ints=_NO_OBJECTS[0],
        obj_reals=_NO_OBJECTS[1],
        pairs=_NO_OBJECTS[2],
        clearance=-np.inf,
    )


# no axis goals, no collision objects: position targets only (goal_kernel replaces them)
_NO_GOALS = (np.zeros(0, dtype=np.int64), np.zeros((0, 3)))
_NO_OBJECTS = (np.zeros((0, 2), dtype=np.int64), np.zeros((0, 15)), np.zeros((0, 2), dtype=np.int64))


def goal_kernel(kernel: LocalKernel, goals: Goals | None) -> LocalKernel:
    """``kernel`` with the axis goals and the clearance row of ``goals`` (a :class:`~coopik.goals.Goals`).

    The axis rows are weighted (tool axis and direction both times the weight): give the goals
    of :meth:`~coopik.goals.Goals.for_tolerances`, whose weights make a row below the position
    tolerance an angle below the angle tolerance. The clearance row's target sits two
    tolerances above the clearance, so that a reached point keeps it with round-off to spare.
    """
    if goals is None:
        return kernel
    kernel = kernel._replace(
        goal_frames=np.ascontiguousarray(goals.frames, dtype=np.int64),
        goal_axes=np.ascontiguousarray(goals.axes * goals.weights[:, None]),
    )
    if goals.collision is not None:
        # a held object's placement at the first point (tracking passes one at a time); set with collision
        arrays: CollisionArrays = goals.collision_arrays(0)  # type: ignore[assignment]
        kernel = kernel._replace(
            obj_ints=arrays.obj_ints,
            obj_reals=arrays.obj_reals,
            pairs=arrays.pairs,
            clearance=float(goals.clearance + 2.0 * kernel.tolerance),
        )
    return kernel


def goal_targets(targets: np.ndarray, goals: Goals | None, k: int | slice = 0) -> np.ndarray:
    """The position targets (n_ee, 3) or (K, n_ee, 3) with the goals' weighted directions appended."""
    if goals is None or goals.count == 0:
        return targets
    return np.ascontiguousarray(np.concatenate([targets, goals.goal_rows(k)], axis=-2))
