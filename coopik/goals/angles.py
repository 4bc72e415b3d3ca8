"""The angles of orientation errors: between two axes, and between two rotations, exact near 0."""

from __future__ import annotations

import numpy as np

__all__ = ["axis_angles", "rotation_angles"]


def axis_angles(tool_axes: np.ndarray, directions: np.ndarray) -> np.ndarray:
    """Angle [rad] between world tool axes and directions (..., 3), by atan2 (exact near 0 and pi)."""
    a, b = tool_axes, directions
    # the cross product's components written out: np.cross costs ~20 us a call in axis handling
    cx = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    cy = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    cz = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    dot = a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1] + a[..., 2] * b[..., 2]
    return np.arctan2(np.sqrt(cx * cx + cy * cy + cz * cz), dot)


def rotation_angles(rotations: np.ndarray, targets: np.ndarray) -> np.ndarray:
    """Geodesic angle [rad] between rotations (..., 3, 3) and target rotations, exact near 0."""
    E = np.swapaxes(targets, -1, -2) @ rotations
    s = 0.5 * np.sqrt(
        (E[..., 2, 1] - E[..., 1, 2]) ** 2 + (E[..., 0, 2] - E[..., 2, 0]) ** 2 + (E[..., 1, 0] - E[..., 0, 1]) ** 2
    )
    c = 0.5 * (np.trace(E, axis1=-2, axis2=-1) - 1.0)
    return np.arctan2(s, c)
