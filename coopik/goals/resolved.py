"""A run's goals as the solvers read them: :class:`Goals`, from :func:`resolve_goals`, and how they are measured."""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, replace

import numpy as np

from coopik.exceptions import InputError, SettingsError
from coopik.goals.angles import axis_angles, rotation_angles
from coopik.goals.settings import (
    ORIENTATION_FRAMES,
    CollisionSettings,
    Orientation,
    as_collision,
    as_orientations,
    rotation_matrix,
)
from coopik.poses.rotations import as_rotations

__all__ = ["NOTHING_CHECKED", "Goals", "resolve_goals", "nothing_checked_reason"]

NOTHING_CHECKED = "nothing checked"  # how a run with collision avoidance but no pair to check says so


@dataclass(eq=False)
class Goals:
    """The orientation targets and the collision avoidance of a run, as the solvers read them.

    G axis goals, each on one end-effector; a full rotation is two of them (the tool's x and z
    axes). The directions are per path point (they turn with the object for ``frame: object``).
    """

    frames: np.ndarray  # (G,) int64 the end-effector of each axis goal
    axes: np.ndarray  # (G, 3) each goal's unit tool axis in its end-effector frame
    weights: np.ndarray  # (G,) [m/rad] each goal's weight
    directions: np.ndarray  # (M, G, 3) each goal's unit world direction at every path point
    targets: list[Orientation | None] | None  # the targets asked for, one per end-effector (None: no orientation)
    collision: object | None  # the robot's coopik.model.collision.CollisionModel (None: no collision avoidance)
    settings: CollisionSettings | None  # the collision settings (None: off)
    rotations: np.ndarray | None = None  # (M, n_ee, 3, 3) the full-rotation targets in the world (NaN where none)
    auto_disabled: tuple[tuple[str, str], ...] = ()  # link pairs of one robot never checked: always closer than c

    @property
    def count(self) -> int:
        """G, the number of axis goals."""
        return int(self.frames.shape[0])

    @property
    def clearance(self) -> float:
        """[m] the least distance asked for (-inf without collision avoidance)."""
        return -math.inf if self.settings is None else float(self.settings.clearance)

    @property
    def has_orientation(self) -> bool:
        """Whether any end-effector has an orientation target."""
        return self.targets is not None

    def part(self, start: int, stop: int) -> Goals:
        """The goals of path points ``start:stop``."""
        rotations = None if self.rotations is None else self.rotations[start:stop]
        return replace(self, directions=self.directions[start:stop], rotations=rotations)

    def chord_tolerances(self, angle_tolerance: float) -> np.ndarray:
        """(G,) the chord ``|d - R a|`` below which each axis goal holds its target within ``angle_tolerance`` [rad].

        An axis target's chord is ``2 sin(eps / 2)``. Each of a full rotation's two axes gets
        ``eps / sqrt(2)``: both within it keep the rotation's geodesic angle below ``eps`` (the
        error rotation's vector has at most the two axes' errors squared, summed, as its square).
        """
        eps = np.full(self.count, min(float(angle_tolerance), math.pi))
        for g, e in enumerate(self.frames):
            if self.targets[e].rotation is not None:
                eps[g] /= math.sqrt(2.0)
        return 2.0 * np.sin(0.5 * eps)

    def for_tolerances(self, tolerance: float, angle_tolerance: float) -> Goals:
        """These goals with each weight set so that a row triple ``w (d - R a)`` below ``tolerance`` [m] is the target met.

        What a solver that reaches every residual row below the position tolerance (``lm``)
        needs: its axis rows then stop where the angle tolerance [rad] holds. The weight is at
        least 1: a looser angle tolerance still asks the chord below the position tolerance's
        number, because rows weighted far down barely move the damped steps (measured: weight
        1e-5 left 54 of 100 circle points unreached).
        """
        return replace(self, weights=np.maximum(1.0, float(tolerance) / self.chord_tolerances(angle_tolerance)))

    def goal_rows(self, k: int | slice) -> np.ndarray:
        """Weighted world directions ``w d`` of point(s) ``k``: the target rows after the positions."""
        return self.directions[k] * self.weights[:, None]

    def measure(self, robot, X: np.ndarray) -> tuple[np.ndarray | None, np.ndarray | None]:
        """Orientation errors (K, n_ee) [rad] (NaN where free) and clearance (K,) [m] of X (K, D).

        Point k of X is path point k of these goals (take a :meth:`part` first). Each is None
        when the run has no such goal.
        """
        errors = clearance = None
        if self.targets is not None:
            _, rotations = robot.placements(X)
            errors = np.full((X.shape[0], len(self.targets)), np.nan)
            for e, target in enumerate(self.targets):
                if target is None:
                    continue
                if target.rotation is not None:
                    errors[:, e] = rotation_angles(rotations[:, e], self.rotations[: X.shape[0], e])
                else:
                    g = int(np.flatnonzero(self.frames == e)[0])
                    world_axes = rotations[:, e] @ self.axes[g]
                    errors[:, e] = axis_angles(world_axes, self.directions[: X.shape[0], g])
        if self.collision is not None:
            clearance, _ = self.collision.clearances(X)
        return errors, clearance

    def met(self, orientation_errors, clearance, tolerance: float) -> np.ndarray | bool:
        """Where the measured goals hold: every orientation error below ``tolerance`` [rad], the clearance kept."""
        ok = True
        if orientation_errors is not None:
            ok = np.all(np.isnan(orientation_errors) | (orientation_errors < tolerance), axis=-1)
        if clearance is not None:
            ok = ok & (clearance >= self.clearance)
        return ok

    def summary(self) -> dict:
        """The goals as plain values (``summary.json``'s ``goals``; the viewer draws from it).

        ``orientation`` and ``collision`` as asked; ``auto_disabled`` the link pairs left out
        because they never keep the clearance; ``frames``, ``axes`` and ``directions`` (M, G, 3)
        the resolved axis goals, unit, in the world.
        """
        return {
            "orientation": None if self.targets is None else [None if t is None else t.to_dict() for t in self.targets],
            "collision": None if self.settings is None else self.settings.to_dict(),
            "auto_disabled": [list(pair) for pair in self.auto_disabled],
            "frames": self.frames.tolist(),
            "axes": self.axes.tolist(),
            "directions": self.directions.tolist(),
        }


def _collision_model(robot, settings: CollisionSettings):
    """The robot's collision model for ``settings`` and the pairs it left out, built once per robot and settings."""
    from coopik.model.collision import CollisionModel
    from coopik.model.shipped import shipped_srdf

    srdf = settings.srdf if settings.srdf is not None else shipped_srdf(robot)
    cache = robot.__dict__.setdefault("_collision_models", {})
    key = (None if srdf is None else str(srdf), settings.disabled, float(settings.clearance))
    if key not in cache:
        model = CollisionModel(robot, disabled=settings.disabled, srdf=srdf)
        always = _always_within(robot, model, settings.clearance)
        if always:  # links of one robot that can never keep the clearance (a hub on its mount)
            model = CollisionModel(robot, disabled=settings.disabled + always, srdf=srdf)
        cache[key] = model, always
        reason = nothing_checked_reason(model)
        if reason is not None:  # once per robot and settings: the clearance alone would read inf m
            warnings.warn(f"collision avoidance asked for, but {reason}: {NOTHING_CHECKED}", UserWarning, stacklevel=3)
    return cache[key]


def nothing_checked_reason(model) -> str | None:
    """Why the collision ``model`` checks no pair (its clearance is then inf), or None when it checks some."""
    if model.n_pairs:
        return None
    if not model.objects:
        return "the robot has no collision geometry"
    return "every pair of its collision objects is disabled or adjacent"


_SAMPLES = 1000  # configurations sampled to find a robot's links that never keep the clearance


def _always_within(robot, model, clearance: float) -> tuple[tuple[str, str], ...]:
    """Pairs of one robot's links closer than ``clearance`` in every sampled configuration.

    What a setup assistant disables by sampling: only pairs within one robot, whose distance
    does not depend on where the bases stand (unbounded variables are sampled at 0).
    """
    from coopik.model.collision import WITHIN

    rng = np.random.default_rng(0)
    lower = np.where(np.isfinite(robot.lower), robot.lower, 0.0)
    upper = np.where(np.isfinite(robot.upper), robot.upper, 0.0)
    X = lower + rng.random((_SAMPLES, robot.dof)) * (upper - lower)
    distances = model.pair_distances(X)
    return tuple(
        p.links
        for p, d in zip(model.pairs, distances.max(axis=0) if len(X) else [])
        if p.kind == WITHIN and d < clearance
    )


def resolve_goals(
    robot,
    orientation=None,
    collision=None,
    points: int = 1,
    object_rotations: np.ndarray | None = None,
) -> Goals | None:
    """The :class:`Goals` of a run of ``points`` path points, or None when it asks for neither.

    Args:
        robot: the cooperative robot.
        orientation: one :class:`Orientation` (or mapping, or None) per end-effector, or None.
        collision: :class:`CollisionSettings`, a mapping, True (the defaults) or None/False (off).
        points: M, the number of path points.
        object_rotations: (M, 3, 3) the held object's rotations, for targets in its frame.

    Raises:
        SettingsError: a wrong target or collision setting, or ``frame: object`` without an object.
        InputError: ``object_rotations`` that are not M rotation matrices.
        ModelError: collision avoidance on a robot without collision geometry.
    """
    targets = as_orientations(orientation, robot.n_ee)
    settings = as_collision(collision)
    if targets is None and settings is None:
        return None
    if object_rotations is not None:
        object_rotations = as_rotations(object_rotations, "object_rotations")
        if object_rotations.shape[0] != points:
            raise InputError(
                f"object_rotations has {object_rotations.shape[0]} rotations for a path of {points} points",
                name="object_rotations",
            )
    frames, axes, weights, directions = [], [], [], []
    rotations = None
    for e, target in enumerate(targets or []):
        if target is None:
            continue
        if target.frame == "object" and object_rotations is None:
            raise SettingsError(
                f"orientation of end-effector {e}: frame 'object' needs a held object (coopik.track_object, "
                "track_path's object_rotations, or a task's object:); use frame 'world'",
                field="frame",
                choices=list(ORIENTATION_FRAMES),
            )
        turn = object_rotations if target.frame == "object" else np.broadcast_to(np.eye(3), (points, 3, 3))
        for axis, direction in target.goals():
            frames.append(e)
            axes.append(axis)
            weights.append(float(target.weight))
            directions.append(turn @ direction)
        if target.rotation is not None:
            if rotations is None:
                rotations = np.full((points, robot.n_ee, 3, 3), np.nan)
            rotations[:, e] = turn @ rotation_matrix(target.rotation, "rotation")
    G = len(frames)
    model, always = (None, ()) if settings is None else _collision_model(robot, settings)
    return Goals(
        frames=np.array(frames, dtype=np.int64),
        axes=np.array(axes, dtype=float).reshape(G, 3),
        weights=np.array(weights, dtype=float),
        directions=np.ascontiguousarray(np.stack(directions, axis=1) if G else np.zeros((points, 0, 3))),
        targets=targets,
        collision=model,
        settings=settings,
        rotations=rotations,
        auto_disabled=always,
    )
