"""The orientation targets and collision settings a user gives: :class:`Orientation`, :class:`CollisionSettings`, checked."""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from coopik.exceptions import SettingsError

__all__ = [
    "AXES",
    "ORIENTATION_FRAMES",
    "DEFAULT_CLEARANCE",
    "Orientation",
    "CollisionSettings",
    "as_orientations",
    "as_collision",
    "rotation_matrix",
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


def rotation_matrix(value: Any, name: str) -> np.ndarray:
    """``value`` as a 3x3 proper rotation (within 1e-6), or a :class:`SettingsError` naming ``name``."""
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
            rotation_matrix(self.rotation, "rotation")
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
        R = rotation_matrix(self.rotation, "rotation")
        return [(np.array(AXES["x"]), R[:, 0].copy()), (np.array(AXES["z"]), R[:, 2].copy())]

    def to_dict(self) -> dict:
        """The target as plain values (for summaries and task files)."""
        out = {"frame": self.frame, "weight": float(self.weight)}
        if self.rotation is None:
            out["axis"] = self.axis if isinstance(self.axis, str) else [float(v) for v in self.axis]
            out["direction"] = [float(v) for v in self.direction]  # type: ignore[union-attr]  # __post_init__: direction is set when rotation is None
        else:
            out["rotation"] = np.asarray(self.rotation, dtype=float).tolist()
        return out

    @classmethod
    def from_dict(cls, values: Mapping[str, Any]) -> Orientation:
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


def as_orientations(
    orientation: Sequence[Orientation | Mapping[str, Any] | None] | None, n_ee: int
) -> list[Orientation | None] | None:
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


def as_collision(collision: CollisionSettings | Mapping[str, Any] | bool | None) -> CollisionSettings | None:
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
