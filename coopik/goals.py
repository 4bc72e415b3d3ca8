"""What a task asks beyond positions: orientation targets and collision avoidance, resolved for a run.

The user-facing pieces are two settings classes:

- :class:`Orientation`, one per end-effector (None leaves it free): a tool axis aligned with a
  direction (``axis`` and ``direction``, what a 5-DOF youBot arm can do), or a full rotation
  (``rotation``), given in the world or in the held object's frame.
- :class:`CollisionSettings`: the least distance [m] every checked pair of collision objects
  must keep, and which pairs are not checked.

:func:`resolve_goals` turns them into :class:`Goals`, what the solvers read: the axis goals
(a full rotation is two of them, the tool's x and z axes), the world direction of each goal at
each path point, and the robot's :class:`~coopik.collision.CollisionModel`. The local solver
adds a residual row triple ``w (d - R a)`` per axis goal and one row ``max(0, c - d_min)`` for
the clearance; the population objective adds the same terms to f'. Whatever solved a point,
:meth:`Goals.measure` measures its orientation errors [rad] and clearance [m] with the robot's
kinematics, and a point closer than the clearance or off an orientation target is not found.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from .exceptions import InputError, SettingsError
from .poses.rotations import as_rotations

__all__ = [
    "AXES",
    "ORIENTATION_FRAMES",
    "DEFAULT_CLEARANCE",
    "Orientation",
    "CollisionSettings",
    "Goals",
    "resolve_goals",
    "as_orientations",
    "as_collision",
    "axis_angles",
    "rotation_angles",
]

AXES = {
    "x": (1.0, 0.0, 0.0),
    "y": (0.0, 1.0, 0.0),
    "z": (0.0, 0.0, 1.0),
    "-x": (-1.0, 0.0, 0.0),
    "-y": (0.0, -1.0, 0.0),
    "-z": (0.0, 0.0, -1.0),
}
ORIENTATION_FRAMES = ("world", "object")
DEFAULT_CLEARANCE = 0.02  # [m] the default least distance between collision objects


def _unit(value, name: str) -> np.ndarray:
    try:
        v = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise SettingsError(f"'{name}' must be 3 numbers, got {value!r}", field=name) from None
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise SettingsError(f"'{name}' must be 3 finite numbers, got {value!r}", field=name)
    norm = float(np.linalg.norm(v))
    if norm < 1e-9:
        raise SettingsError(f"'{name}' must not be the zero vector, got {value!r}", field=name)
    return v / norm


def _rotation(value, name: str) -> np.ndarray:
    try:
        R = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise SettingsError(f"'{name}' must be a 3x3 rotation matrix, got {value!r}", field=name) from None
    if R.shape != (3, 3) or not np.all(np.isfinite(R)):
        raise SettingsError(f"'{name}' must be a 3x3 rotation matrix (3 rows of 3 numbers), got {value!r}", field=name)
    if np.abs(R.T @ R - np.eye(3)).max() > 1e-6 or np.linalg.det(R) < 0:
        raise SettingsError(
            f"'{name}' is not a rotation matrix (R^T R = I within 1e-6 and det R = +1), got {R.tolist()}", field=name
        )
    return R


@dataclass(frozen=True)
class Orientation:
    """The orientation target of one end-effector: an axis along a direction, or a full rotation.

    Example:
        >>> Orientation(axis="z", direction=(0.0, 1.0, 0.0))  # the tool's z axis along world +y
        >>> Orientation(rotation=np.eye(3), frame="object")  # the gripper turns with the object
    """

    axis: str | tuple[float, float, float] = (
        "z"  # the tool axis, in the end-effector frame: x, y, z, -x, -y, -z or 3 numbers
    )
    direction: tuple[float, float, float] | None = (
        None  # the direction the axis must point along (normalised), in ``frame``
    )
    rotation: tuple | None = (
        None  # (3, 3) the end-effector frame's rotation in ``frame``, instead of axis and direction
    )
    frame: str = "world"  # "world", or "object": turns with the held object (coopik.track_object)
    weight: float = 1.0  # [m/rad] weight of its residual against the position errors [m]

    def __post_init__(self):
        self.validate()

    def validate(self) -> None:
        """Raise :class:`SettingsError` naming the field that is wrong."""
        if (self.direction is None) == (self.rotation is None):
            raise SettingsError(
                "an orientation target needs exactly one of 'direction' (with 'axis') or 'rotation'", field="direction"
            )
        if self.direction is not None:
            self.tool_axis()
            _unit(self.direction, "direction")
        else:
            _rotation(self.rotation, "rotation")
        if self.frame not in ORIENTATION_FRAMES:
            raise SettingsError(
                f"'frame' must be one of {', '.join(ORIENTATION_FRAMES)}, got {self.frame!r}",
                field="frame",
                choices=list(ORIENTATION_FRAMES),
            )
        w = self.weight
        if isinstance(w, bool) or not isinstance(w, numbers.Real) or not math.isfinite(w) or w <= 0:
            raise SettingsError(f"'weight' must be a finite number > 0 [m/rad], got {w!r}", field="weight")

    def tool_axis(self) -> np.ndarray:
        """(3,) the unit tool axis in the end-effector frame."""
        if isinstance(self.axis, str):
            if self.axis not in AXES:
                raise SettingsError(
                    f"'axis' must be one of {', '.join(AXES)} or 3 numbers, got {self.axis!r}",
                    field="axis",
                    choices=list(AXES),
                )
            return np.array(AXES[self.axis])
        return _unit(self.axis, "axis")

    def goals(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """``(tool axis, direction in frame)`` of each axis goal: one, or two (x and z) for a rotation."""
        if self.rotation is None:
            return [(self.tool_axis(), _unit(self.direction, "direction"))]
        R = _rotation(self.rotation, "rotation")
        return [(np.array(AXES["x"]), R[:, 0].copy()), (np.array(AXES["z"]), R[:, 2].copy())]

    def to_dict(self) -> dict:
        """The target as plain values (for summaries and task files)."""
        out = {"frame": self.frame, "weight": float(self.weight)}
        if self.rotation is None:
            out["axis"] = self.axis if isinstance(self.axis, str) else [float(v) for v in self.axis]
            out["direction"] = [float(v) for v in self.direction]
        else:
            out["rotation"] = np.asarray(self.rotation, dtype=float).tolist()
        return out

    @classmethod
    def from_dict(cls, values: dict) -> Orientation:
        """A target from a mapping (a task file's entry), rejecting unknown keys."""
        known = ("axis", "direction", "rotation", "frame", "weight")
        if not isinstance(values, dict):
            raise SettingsError(f"an orientation target must be a mapping of {', '.join(known)}, got {values!r}")
        _refuse_unknown(values, known, "orientation")
        values = dict(values)
        for key in ("direction", "axis"):
            if isinstance(values.get(key), list):
                values[key] = tuple(values[key])
        return cls(**values)


@dataclass(frozen=True)
class CollisionSettings:
    """Collision avoidance: the least distance between the checked collision objects, and the unchecked pairs."""

    clearance: float = DEFAULT_CLEARANCE  # [m] every checked pair keeps at least this distance
    srdf: str | None = None  # an SRDF file whose <disable_collisions> pairs are not checked (None: the shipped model's)
    disabled: tuple[tuple[str, str], ...] = ()  # (link_a, link_b) pairs not checked, besides the SRDF's

    def __post_init__(self):
        c = self.clearance
        if isinstance(c, bool) or not isinstance(c, numbers.Real) or not math.isfinite(c) or c < 0:
            raise SettingsError(f"'clearance' must be a finite number >= 0 [m], got {c!r}", field="clearance")
        if self.srdf is not None and not isinstance(self.srdf, (str, Path)):
            raise SettingsError(f"'srdf' must be a file path, got {self.srdf!r}", field="srdf")
        if self.srdf is not None and not Path(self.srdf).is_file():
            raise SettingsError(f"'srdf': no such file {str(self.srdf)!r}", field="srdf")
        try:
            pairs = tuple((str(a), str(b)) for a, b in self.disabled)
        except (TypeError, ValueError):
            raise SettingsError(
                f"'disabled' must be (link_a, link_b) pairs, got {self.disabled!r}", field="disabled"
            ) from None
        object.__setattr__(self, "disabled", pairs)

    def to_dict(self) -> dict:
        """The settings as plain values."""
        out = asdict(self)
        out["srdf"] = None if self.srdf is None else str(self.srdf)
        out["disabled"] = [list(p) for p in self.disabled]
        return out


def _refuse_unknown(values: dict, known: tuple[str, ...], what: str) -> None:
    """A :class:`SettingsError` naming the first key of ``values`` not in ``known``."""
    unknown = [k for k in values if k not in known]
    if unknown:
        raise SettingsError(
            f"unknown {what} key(s) {', '.join(map(str, unknown))}; valid: {', '.join(known)}",
            field=str(unknown[0]),
            choices=list(known),
        )


def as_orientations(orientation, n_ee: int) -> list[Orientation | None] | None:
    """``orientation`` as one :class:`Orientation` or None per end-effector (None: no targets at all).

    Entries may be :class:`Orientation` objects or mappings (a task file's).

    Raises:
        SettingsError: not one entry per end-effector, or a wrong entry (the field is named).
    """
    if orientation is None:
        return None
    if isinstance(orientation, (Orientation, dict, str)) or not isinstance(orientation, Sequence):
        raise SettingsError(
            f"orientation must be a list of one target (or None) per end-effector ({n_ee}), got {orientation!r}",
            field="orientation",
        )
    if len(orientation) != n_ee:
        raise SettingsError(
            f"orientation has {len(orientation)} entries but the robot has {n_ee} end-effectors: "
            "give one target (or None, free) per end-effector, master first",
            field="orientation",
        )
    out = [o if o is None or isinstance(o, Orientation) else Orientation.from_dict(o) for o in orientation]
    return out if any(o is not None for o in out) else None


def as_collision(collision) -> CollisionSettings | None:
    """``collision`` as :class:`CollisionSettings`: None/False off, True the defaults, a mapping its values."""
    if collision is None or collision is False:
        return None
    if collision is True:
        return CollisionSettings()
    if isinstance(collision, CollisionSettings):
        return collision
    if isinstance(collision, dict):
        _refuse_unknown(collision, ("clearance", "srdf", "disabled"), "collision")
        return CollisionSettings(**collision)
    raise SettingsError(
        f"collision must be True, False/None (off), a CollisionSettings or a mapping such as "
        f"{{'clearance': 0.02}}, got {collision!r}",
        field="collision",
    )


def axis_angles(tool_axes: np.ndarray, directions: np.ndarray) -> np.ndarray:
    """Angle [rad] between world tool axes and directions (..., 3), by atan2 (exact near 0 and pi)."""
    cross = np.linalg.norm(np.cross(tool_axes, directions), axis=-1)
    return np.arctan2(cross, np.sum(tool_axes * directions, axis=-1))


def rotation_angles(rotations: np.ndarray, targets: np.ndarray) -> np.ndarray:
    """Geodesic angle [rad] between rotations (..., 3, 3) and target rotations, exact near 0."""
    E = np.swapaxes(targets, -1, -2) @ rotations
    s = 0.5 * np.sqrt(
        (E[..., 2, 1] - E[..., 1, 2]) ** 2 + (E[..., 0, 2] - E[..., 2, 0]) ** 2 + (E[..., 1, 0] - E[..., 0, 1]) ** 2
    )
    c = 0.5 * (np.trace(E, axis1=-2, axis2=-1) - 1.0)
    return np.arctan2(s, c)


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
    collision: object | None  # the robot's coopik.collision.CollisionModel (None: no collision avoidance)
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
        return Goals(
            self.frames,
            self.axes,
            self.weights,
            self.directions[start:stop],
            self.targets,
            self.collision,
            self.settings,
            rotations,
            self.auto_disabled,
        )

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
        out = self.part(0, self.directions.shape[0])
        out.weights = np.maximum(1.0, float(tolerance) / self.chord_tolerances(angle_tolerance))
        return out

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
    from .collision import CollisionModel
    from .shipped import shipped_srdf

    srdf = settings.srdf if settings.srdf is not None else shipped_srdf(robot)
    cache = robot.__dict__.setdefault("_collision_models", {})
    key = (None if srdf is None else str(srdf), settings.disabled, float(settings.clearance))
    if key not in cache:
        model = CollisionModel(robot, disabled=settings.disabled, srdf=srdf)
        always = _always_within(robot, model, settings.clearance)
        if always:  # links of one robot that can never keep the clearance (a hub on its mount)
            model = CollisionModel(robot, disabled=settings.disabled + always, srdf=srdf)
        cache[key] = model, always
    return cache[key]


_SAMPLES = 1000  # configurations sampled to find a robot's links that never keep the clearance


def _always_within(robot, model, clearance: float) -> tuple[tuple[str, str], ...]:
    """Pairs of one robot's links closer than ``clearance`` in every sampled configuration.

    What a setup assistant disables by sampling: only pairs within one robot, whose distance
    does not depend on where the bases stand (unbounded variables are sampled at 0).
    """
    from .collision import WITHIN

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
            rotations[:, e] = turn @ _rotation(target.rotation, "rotation")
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
