"""The held object's poses over a task: :class:`ObjectPoses`, positions and rotations, checked."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coopik.exceptions import InputError
from coopik.poses.rotations import as_rotations, quaternion_from_rotation, yaw_of

__all__ = ["ObjectPoses", "as_positions"]


def as_positions(value: object, name: str, minimum: int = 1) -> np.ndarray:
    """``value`` as an (M, 3) float array of finite positions.

    Args:
        value: an array-like of shape (M, 3).
        name: the argument's name, for the error.
        minimum: the fewest rows M allowed.

    Returns:
        A new (M, 3) float64 array [m].

    Raises:
        InputError: not numbers, another shape, fewer than ``minimum`` rows, or NaN or infinite values.
    """
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be an (M, 3) array of positions [m]", name=name) from None
    if arr.ndim != 2 or arr.shape[1] != 3 or arr.shape[0] < minimum:
        raise InputError(f"{name} must have shape (M >= {minimum}, 3), got {arr.shape}", name=name)
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{name} has NaN or infinite values", name=name)
    return arr


@dataclass(frozen=True, eq=False)
class ObjectPoses:
    """Poses of the held object, one per path point: where it is and how it is turned.

    Both arrays are copied, checked and made read-only on construction.

    Attributes:
        positions: (M, 3) origin of the object frame in the world frame [m].
        rotations: (M, 3, 3) world-from-object rotations [-]: column j is the object's j-th
            axis in world coordinates, so a point ``g`` of the object is at ``p + R g``.

    Raises:
        InputError: a shape other than (M, 3) and (M, 3, 3) with the same M >= 1, NaN or infinite
            values, or a matrix that is not a proper rotation (orthonormal, det +1, within 1e-9).
    """

    positions: np.ndarray  # (M, 3) [m]
    rotations: np.ndarray  # (M, 3, 3) world from object [-]

    def __post_init__(self) -> None:
        positions = as_positions(self.positions, "positions")
        rotations = as_rotations(self.rotations, "rotations")
        if rotations.shape[0] != positions.shape[0]:
            raise InputError(
                f"rotations has {rotations.shape[0]} poses but positions has {positions.shape[0]}", name="rotations"
            )
        positions.flags.writeable = False
        rotations.flags.writeable = False
        # frozen: the checked copies replace the arguments once, here
        object.__setattr__(self, "positions", positions)
        object.__setattr__(self, "rotations", rotations)

    def __len__(self) -> int:
        return int(self.positions.shape[0])

    def quaternions(self) -> np.ndarray:
        """The rotations as unit quaternions.

        Returns:
            (M, 4) quaternions ``(x, y, z, w)`` with ``w >= 0``.
        """
        return quaternion_from_rotation(self.rotations)

    def yaws(self) -> np.ndarray:
        """The heading of the object's x axis in the world xy plane.

        Returns:
            (M,) angles [rad] from the world x axis, counter-clockwise, unwrapped (consecutive
            values never differ by more than pi).
        """
        return yaw_of(self.rotations)
