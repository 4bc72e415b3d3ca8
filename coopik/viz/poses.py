"""Placements of the scene's markers: unit cylinders spanning two points, as meshcat draws them."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

__all__ = ["bar_pose", "pose_matrix", "y_to"]

_Y = np.array([0.0, 1.0, 0.0])


def y_to(direction: np.ndarray) -> list[float]:
    """The quaternion (x, y, z, w) turning the y axis onto ``direction`` (3,); the identity for a zero one.

    meshcat's cylinders lie along their local y axis (three.js convention).
    """
    import pinocchio as pin

    length = float(np.linalg.norm(direction))
    if length < 1e-9:
        return [0.0, 0.0, 0.0, 1.0]
    return [float(c) for c in pin.Quaternion.FromTwoVectors(_Y, np.asarray(direction, dtype=float) / length).coeffs()]


def bar_pose(p: np.ndarray, q: np.ndarray) -> tuple[list[float], list[float], list[float]]:
    """Position, quaternion (x, y, z, w) and scale of a unit cylinder spanning p -> q."""
    d = q - p
    length = float(np.linalg.norm(d))
    mid = 0.5 * (p + q)
    return [float(c) for c in mid], y_to(d), [1.0, max(length, 1e-6), 1.0]


def pose_matrix(position: Sequence[float], quat: Sequence[float], scale: Sequence[float]) -> np.ndarray:
    """The 4x4 transform of a position, quaternion (x, y, z, w) and scale."""
    import pinocchio as pin

    x, y, z, w = quat
    T = np.eye(4)
    T[:3, :3] = pin.Quaternion(w, x, y, z).toRotationMatrix() @ np.diag(scale)
    T[:3, 3] = position
    return T
