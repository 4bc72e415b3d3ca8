"""A run's goals as the solvers read them: :class:`Goals`, from :func:`resolve_goals`, and how they are measured."""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from coopik._core.caches import cache_for
from coopik.exceptions import InputError, SettingsError
from coopik.goals.angles import axis_angles, rotation_angles
from coopik.goals.settings import (
    DEFAULT_CLEARANCE,
    ORIENTATION_FRAMES,
    CollisionSettings,
    Orientation,
    as_collision,
    as_orientations,
    rotation_matrix,
)
from coopik.poses.rotations import as_rotations

if TYPE_CHECKING:
    from coopik.model.collision.model import CollisionArrays, CollisionModel
    from coopik.model.collision.obstacles import Obstacle
    from coopik.model.robot import CooperativeRobot

__all__ = [
    "NOTHING_CHECKED",
    "Goals",
    "resolve_goals",
    "collision_default",
    "collision_asked",
    "has_collision_geometry",
    "nothing_checked_reason",
]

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
    collision: CollisionModel | None  # the robot's coopik.model.collision.CollisionModel (None: no collision avoidance)
    settings: CollisionSettings | None  # the collision settings (None: off)
    rotations: np.ndarray | None = None  # (M, n_ee, 3, 3) the full-rotation targets in the world (NaN where none)
    auto_disabled: tuple[tuple[str, str], ...] = ()  # link pairs of one robot never checked: always closer than c
    held: bool = False  # directions in a held object's frame: resolved per path, with the object's rotations
    object_poses: tuple[np.ndarray, np.ndarray] | None = (
        None  # the held object's rotations (M, 3, 3), origins (M, 3) [m]
    )
    note: str = ""  # how collision avoidance was decided, when it was not asked for (collision=None)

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

    @property
    def moves_object(self) -> bool:
        """Whether a held object with a shape is a collision body: its placement changes from point to point."""
        return self.collision is not None and self.collision.held is not None and self.object_poses is not None

    @property
    def kernel_rows(self) -> tuple[bool, bool]:
        """(axis rows?, a clearance row?): the rows the goals add to the compiled solvers.

        Each combination compiles apart; collision avoidance that checks no pair adds no row.
        """
        return self.count > 0, self.collision is not None and self.collision.arrays.pairs.shape[0] > 0

    def judge(self, robot: CooperativeRobot, solution: Any, angle_tolerance: float) -> None:
        """Measure one solved point's goals and judge it, in place (an :class:`~coopik.solvers.IKSolution`).

        Sets its ``orientation_errors`` (n_ee,) [rad] and ``clearance`` [m] (None where the run
        has no such goal) and keeps it ``found`` only if they meet ``angle_tolerance`` and the
        clearance asked.
        """
        errors, clearance = self.measure(robot, solution.x[None])
        solution.orientation_errors = None if errors is None else errors[0]
        solution.clearance = None if clearance is None else float(clearance[0])
        solution.found = bool(
            solution.found and self.met(solution.orientation_errors, solution.clearance, angle_tolerance)
        )

    def part(self, start: int, stop: int) -> Goals:
        """The goals of path points ``start:stop``."""
        rotations = None if self.rotations is None else self.rotations[start:stop]
        poses = None if self.object_poses is None else tuple(a[start:stop] for a in self.object_poses)
        # poses has object_poses' two entries: tuple() over a generator types as a tuple of any length
        return replace(self, directions=self.directions[start:stop], rotations=rotations, object_poses=poses)  # type: ignore[arg-type]

    def collision_arrays(self, k: int = 0) -> CollisionArrays | None:
        """The collision kernels' arrays at point ``k`` (the held object placed there), or None without collision avoidance."""
        if self.collision is None:
            return None
        if not self.moves_object:
            return self.collision.arrays
        return self.collision.arrays_at(self.object_poses[0][k], self.object_poses[1][k])  # type: ignore[index]  # moves_object: object_poses is set

    def chord_tolerances(self, angle_tolerance: float) -> np.ndarray:
        """(G,) the chord ``|d - R a|`` below which each axis goal holds its target within ``angle_tolerance`` [rad].

        An axis target's chord is ``2 sin(eps / 2)``. Each of a full rotation's two axes gets
        ``eps / sqrt(2)``: both within it keep the rotation's geodesic angle below ``eps`` (the
        error rotation's vector has at most the two axes' errors squared, summed, as its square).
        """
        eps = np.full(self.count, min(float(angle_tolerance), math.pi))
        for g, e in enumerate(self.frames):
            if self.targets[e].rotation is not None:  # type: ignore[index]  # a goal's end-effector has a target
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

    def measure(self, robot: CooperativeRobot, X: np.ndarray) -> tuple[np.ndarray | None, np.ndarray | None]:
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
                    # a rotation target's rotations are resolved with it
                    errors[:, e] = rotation_angles(rotations[:, e], self.rotations[: X.shape[0], e])  # type: ignore[index]
                else:
                    g = int(np.flatnonzero(self.frames == e)[0])
                    world_axes = rotations[:, e] @ self.axes[g]
                    errors[:, e] = axis_angles(world_axes, self.directions[: X.shape[0], g])
        if self.collision is not None:
            poses = None if self.object_poses is None else tuple(a[: X.shape[0]] for a in self.object_poses)
            clearance, _ = self.collision.clearances(X, poses)  # type: ignore[arg-type]  # object_poses' two entries
        return errors, clearance

    def met(
        self, orientation_errors: np.ndarray | None, clearance: np.ndarray | float | None, tolerance: float
    ) -> np.ndarray | bool:
        """Where the measured goals hold: every orientation error below ``tolerance`` [rad], the clearance kept."""
        ok: np.ndarray | bool = True
        if orientation_errors is not None:
            ok = np.all(np.isnan(orientation_errors) | (orientation_errors < tolerance), axis=-1)
        if clearance is not None:
            ok = ok & (clearance >= self.clearance)
        return ok

    def summary(self) -> dict:
        """The goals as plain values (``summary.json``'s ``goals``; the viewer draws from it).

        ``orientation`` and ``collision`` as asked; ``auto_disabled`` the link pairs left out
        because they never keep the clearance; ``obstacles`` and ``object_shape`` the collision
        bodies that are not links (task-file entries; the object's in its own frame) and
        ``grasped_links`` the links not checked against the object; ``collision_note`` how
        avoidance was decided when it was not asked for; ``frames``, ``axes`` and ``directions``
        (M, G, 3) the resolved axis goals, unit, in the world.
        """
        model = self.collision
        out = {
            "orientation": None if self.targets is None else [None if t is None else t.to_dict() for t in self.targets],
            "collision": None if self.settings is None else self.settings.to_dict(),
            "auto_disabled": [list(pair) for pair in self.auto_disabled],
            "frames": self.frames.tolist(),
            "axes": self.axes.tolist(),
            "directions": self.directions.tolist(),
        }
        if model is not None and (model.obstacles or model.held_shape is not None):
            out["obstacles"] = [o.to_dict() for o in model.obstacles]
            out["object_shape"] = None if model.held_shape is None else model.held_shape.to_dict()
            out["grasped_links"] = model.grasped_links if model.held_shape is not None else []
        if self.moves_object:  # the viewer draws the shape at these poses
            import pinocchio as pin

            out["object_poses"] = {  # moves_object: object_poses is set
                "positions": self.object_poses[1].tolist(),  # type: ignore[index]
                "quaternions": [pin.Quaternion(R).coeffs().tolist() for R in self.object_poses[0]],  # type: ignore[index]
            }
        if self.note:
            out["collision_note"] = self.note
        return out


def _collision_model(robot, settings: CollisionSettings, obstacles=(), held=None):
    """The robot's collision model for ``settings`` and the pairs it left out, built once per robot, settings and bodies."""
    from coopik.model.collision import CollisionModel
    from coopik.model.shipped import shipped_srdf

    srdf = settings.srdf if settings.srdf is not None else shipped_srdf(robot)
    cache = cache_for(robot, "collision_models")
    key = (None if srdf is None else str(srdf), settings.disabled, float(settings.clearance), obstacles, held)
    if key not in cache:
        bodies = {"obstacles": obstacles, "held": held}
        model = CollisionModel(robot, disabled=settings.disabled, srdf=srdf, **bodies)
        always = _always_within(robot, model, settings.clearance)
        if always:  # links of one robot that can never keep the clearance (a hub on its mount)
            model = CollisionModel(robot, disabled=settings.disabled + always, srdf=srdf, **bodies)
        cache[key] = model, always
        reason = nothing_checked_reason(model)
        if reason is not None:  # once per robot and settings: the clearance alone would read inf m
            warnings.warn(f"collision avoidance asked for, but {reason}: {NOTHING_CHECKED}", UserWarning, stacklevel=3)
    return cache[key]


def has_collision_geometry(robot: CooperativeRobot) -> bool:
    """Whether ``robot`` was loaded from a description whose links have collision geometry."""
    if getattr(robot, "source", None) is None:
        return False
    cache = cache_for(robot, "collision_geometry")
    if "_has_collision_geometry" not in cache:
        from coopik.exceptions import ModelError
        from coopik.model.collision import collision_geometry

        try:
            cache["_has_collision_geometry"] = len(collision_geometry(robot).geometryObjects) > 0
        except ModelError:
            cache["_has_collision_geometry"] = False
    return cache["_has_collision_geometry"]


def collision_default(robot: CooperativeRobot, algorithm: str | None = None) -> tuple[CollisionSettings | None, str]:
    """What ``collision=None`` means for ``robot`` and ``algorithm``: the settings (None: off) and why.

    On, with the default clearance, where the model has collision geometry and compiled
    kinematics; off for the paper's population algorithms (:func:`coopik.optimizers.names`),
    which solve the paper's problem (no collision) unless asked, so that its numbers stay.
    """
    from coopik.optimizers import names

    if algorithm is not None and algorithm in names():
        return None, (
            f"collision avoidance off: '{algorithm}' is one of the paper's population algorithms, which solve the "
            "paper's problem unless collision is given"
        )
    if not has_collision_geometry(robot):
        return None, "collision avoidance off: the model has no collision geometry"
    if robot.tree_arrays is None:
        return None, "collision avoidance off: the robot runs on the Pinocchio kinematics backend"
    return CollisionSettings(), (
        f"collision avoidance on by default (clearance {DEFAULT_CLEARANCE} m): the model has collision geometry; "
        "collision=False (task: collision: false) turns it off"
    )


def collision_asked(
    robot: CooperativeRobot,
    collision: CollisionSettings | Mapping | bool | None,
    algorithm: str | None = None,
    bodies: bool = False,
) -> tuple[CollisionSettings | Mapping | bool | None, str]:
    """What ``collision`` asks of a run: ``(collision, note)``, the note empty unless a default applied.

    None is on with the defaults when the run has collision bodies (obstacles, an object shape),
    else :func:`collision_default`'s for ``robot`` and ``algorithm``; any other value stands.
    """
    if collision is None and bodies:
        return True, ""
    if collision is None:
        return collision_default(robot, algorithm)
    return collision, ""


def nothing_checked_reason(model: CollisionModel) -> str | None:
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
    return tuple(p.links for p in model.always_colliding(X, clearance, among=model.pair_kinds() == WITHIN))


def resolve_goals(
    robot: CooperativeRobot,
    orientation: Sequence[Orientation | Mapping | None] | None = None,
    collision: CollisionSettings | Mapping | bool | None = None,
    points: int = 1,
    object_rotations: np.ndarray | None = None,
    *,
    obstacles: Sequence[Obstacle | Mapping] | None = None,
    object_shape: Obstacle | Mapping | None = None,
    object_positions: np.ndarray | None = None,
    algorithm: str | None = None,
) -> Goals | None:
    """The :class:`Goals` of a run of ``points`` path points, or None when it asks for neither.

    Args:
        robot: the cooperative robot.
        orientation: one :class:`Orientation` (or mapping, or None) per end-effector, or None.
        collision: :class:`CollisionSettings`, a mapping, True (the defaults), False (off) or
            None: the default of :func:`collision_default` for ``robot`` and ``algorithm`` (on
            with the defaults whenever obstacles or an object shape are given).
        points: M, the number of path points.
        object_rotations: (M, 3, 3) the held object's rotations, for targets in its frame.
        obstacles: :class:`~coopik.model.collision.obstacles.Obstacle` objects (or task-file
            mappings) fixed in the world, checked against every link.
        object_shape: the held object's shape in its frame (an ``Obstacle``, box, cylinder or
            mesh), a collision body at every point's pose; needs ``object_rotations`` and
            ``object_positions``.
        object_positions: (M, 3) [m] the held object's origins.
        algorithm: the solver's name, for the default.

    Raises:
        SettingsError: a wrong target or collision setting, ``frame: object`` or an object
            shape without an object, or obstacles with ``collision=False``.
        InputError: ``object_rotations`` that are not M rotation matrices.
        ModelError: collision avoidance on a robot without collision geometry.
    """
    from coopik.model.collision.obstacles import as_object_shape, as_obstacles

    targets = as_orientations(orientation, robot.n_ee)
    bodies = as_obstacles(obstacles)
    held = as_object_shape(object_shape)
    with_bodies = bool(bodies) or held is not None
    if collision is False and with_bodies:
        raise SettingsError(
            "obstacles and an object shape are collision bodies: they need collision avoidance, "
            "which collision=False turns off",
            field="collision",
        )
    collision, note = collision_asked(robot, collision, algorithm, with_bodies)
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
    poses = None
    if held is not None:
        if object_rotations is None or object_positions is None:
            raise SettingsError(
                "an object shape needs the held object's poses (coopik.track_object, or a task's object:)",
                field="shape",
            )
        positions = np.asarray(object_positions, dtype=float)
        if positions.shape != (points, 3) or not np.all(np.isfinite(positions)):
            raise InputError(
                f"object_positions must be ({points}, 3) finite [m], got {positions.shape}", name="object_positions"
            )
        poses = (object_rotations, positions)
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
    model, always = (None, ()) if settings is None else _collision_model(robot, settings, bodies, held)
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
        object_poses=poses,
        note=note,
    )
