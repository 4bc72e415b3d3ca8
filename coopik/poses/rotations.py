"""Rotation helpers of the object poses: checks, yaw and roll-pitch-yaw, quaternions and SLERP.

Every function is vectorised over a leading axis. Quaternions are unit ``(x, y, z, w)``
arrays, the order of Pinocchio's ``pin.Quaternion.coeffs()``; a rotation maps object
coordinates to world coordinates. Roll, pitch and yaw are the fixed-axis x, y, z angles,
``R = Rz(yaw) Ry(pitch) Rx(roll)`` (Pinocchio's ``pin.rpy.rpyToMatrix``).
"""

from __future__ import annotations

import numpy as np

from coopik.exceptions import InputError

__all__ = [
    "ROTATION_TOLERANCE",
    "as_rotations",
    "yaw_rotation",
    "rpy_rotation",
    "yaw_of",
    "quaternion_from_rotation",
    "rotation_from_quaternion",
    "slerp",
]

# How far R^T R may be from I, and det R from +1, for R to count as a rotation.
ROTATION_TOLERANCE = 1e-9

# Below this angle [rad] between two quaternions SLERP's sin(theta) loses its digits; the
# normalised straight line between them is then exact to rounding.
_SMALL_ANGLE = 1e-9


def as_rotations(value: object, name: str) -> np.ndarray:
    """``value`` as an (M, 3, 3) float array of proper rotations, checked.

    Args:
        value: an array-like of shape (M, 3, 3), M >= 1.
        name: the argument's name, for the error.

    Returns:
        A new (M, 3, 3) float64 array.

    Raises:
        InputError: not numbers, another shape, NaN or infinite entries, or a matrix that is not
            orthonormal with determinant +1 within :data:`ROTATION_TOLERANCE` (the message
            gives its index).
    """
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be an array of 3x3 rotation matrices", name=name) from None
    if arr.ndim != 3 or arr.shape[1:] != (3, 3) or arr.shape[0] < 1:
        raise InputError(f"{name} must have shape (M >= 1, 3, 3), got {arr.shape}", name=name)
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{name} has NaN or infinite values", name=name)
    gram = np.einsum("mji,mjk->mik", arr, arr) - np.eye(3)
    off = np.max(np.abs(gram), axis=(1, 2))
    det = np.linalg.det(arr)
    bad = np.flatnonzero((off > ROTATION_TOLERANCE) | (np.abs(det - 1.0) > ROTATION_TOLERANCE))
    if bad.size:
        i = int(bad[0])
        raise InputError(
            f"{name}[{i}] is not a rotation: max |R^T R - I| = {off[i]:.3g}, det R = {det[i]:.12g} "
            f"(expected orthonormal with det +1 within {ROTATION_TOLERANCE:g}; {bad.size} bad in all)",
            name=name,
        )
    return arr


def yaw_rotation(yaw: np.ndarray) -> np.ndarray:
    """Rotations about the world z axis.

    Args:
        yaw: (M,) angles [rad], counter-clockwise seen from above.

    Returns:
        (M, 3, 3) rotations ``Rz(yaw)``.
    """
    yaw = np.asarray(yaw, dtype=np.float64)
    c, s = np.cos(yaw), np.sin(yaw)
    out = np.zeros((*yaw.shape, 3, 3))
    out[..., 0, 0] = c
    out[..., 0, 1] = -s
    out[..., 1, 0] = s
    out[..., 1, 1] = c
    out[..., 2, 2] = 1.0
    return out


def rpy_rotation(roll: np.ndarray, pitch: np.ndarray, yaw: np.ndarray) -> np.ndarray:
    """Rotations from roll, pitch and yaw: ``Rz(yaw) Ry(pitch) Rx(roll)``.

    Args:
        roll: (M,) angles about x [rad].
        pitch: (M,) angles about y [rad].
        yaw: (M,) angles about z [rad].

    Returns:
        (M, 3, 3) rotations.
    """
    cr, sr = np.cos(roll), np.sin(roll)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cy, sy = np.cos(yaw), np.sin(yaw)
    out = np.empty((*np.shape(cr), 3, 3))
    out[..., 0, 0] = cy * cp
    out[..., 0, 1] = cy * sp * sr - sy * cr
    out[..., 0, 2] = cy * sp * cr + sy * sr
    out[..., 1, 0] = sy * cp
    out[..., 1, 1] = sy * sp * sr + cy * cr
    out[..., 1, 2] = sy * sp * cr - cy * sr
    out[..., 2, 0] = -sp
    out[..., 2, 1] = cp * sr
    out[..., 2, 2] = cp * cr
    return out


def yaw_of(rotations: np.ndarray) -> np.ndarray:
    """The heading of each rotation's x axis in the world xy plane, unwrapped.

    Args:
        rotations: (M, 3, 3) rotations.

    Returns:
        (M,) angles [rad]; consecutive values never differ by more than pi. For a pure yaw
        ``Rz(a)`` this is ``a`` up to a multiple of 2 pi.
    """
    return np.unwrap(np.arctan2(rotations[:, 1, 0], rotations[:, 0, 0]))


def quaternion_from_rotation(rotations: np.ndarray) -> np.ndarray:
    """Unit quaternions of rotation matrices.

    Each is computed from the largest of its four squared components (w, x, y, z), which keeps
    every division by a number >= 1/2.

    Args:
        rotations: (M, 3, 3) rotations.

    Returns:
        (M, 4) quaternions ``(x, y, z, w)`` with ``w >= 0``.
    """
    r = np.asarray(rotations, dtype=np.float64)
    r00, r01, r02 = r[:, 0, 0], r[:, 0, 1], r[:, 0, 2]
    r10, r11, r12 = r[:, 1, 0], r[:, 1, 1], r[:, 1, 2]
    r20, r21, r22 = r[:, 2, 0], r[:, 2, 1], r[:, 2, 2]
    # 4 q_i^2 - 1 for i = w, x, y, z; the largest is >= 0.
    diag = np.stack([r00 + r11 + r22, r00 - r11 - r22, r11 - r00 - r22, r22 - r00 - r11], axis=1)
    pick = np.argmax(diag, axis=1)
    s = 2.0 * np.sqrt(1.0 + diag[np.arange(r.shape[0]), pick])  # 4 |q_pick|
    # Rows: what 4 q_pick times (w, x, y, z) equals, from the off-diagonal sums and differences.
    wz, wy, wx = r10 - r01, r02 - r20, r21 - r12
    xy, xz, yz = r01 + r10, r02 + r20, r12 + r21
    num = np.empty((r.shape[0], 4))  # (w, x, y, z) * s
    cases = [
        (0, [s * s / 4.0, wx, wy, wz]),
        (1, [wx, s * s / 4.0, xy, xz]),
        (2, [wy, xy, s * s / 4.0, yz]),
        (3, [wz, xz, yz, s * s / 4.0]),
    ]
    for case, parts in cases:
        rows = pick == case
        num[rows] = np.stack([p[rows] for p in parts], axis=1)
    wxyz = num / s[:, None]
    wxyz *= np.where(wxyz[:, :1] < 0.0, -1.0, 1.0)
    return np.ascontiguousarray(wxyz[:, [1, 2, 3, 0]])


def rotation_from_quaternion(quaternions: np.ndarray) -> np.ndarray:
    """Rotation matrices of quaternions (normalised first).

    Args:
        quaternions: (M, 4) quaternions ``(x, y, z, w)``, not zero.

    Returns:
        (M, 3, 3) rotations.
    """
    q = np.asarray(quaternions, dtype=np.float64)
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    x, y, z, w = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    out = np.empty((q.shape[0], 3, 3))
    out[:, 0, 0] = 1.0 - 2.0 * (y * y + z * z)
    out[:, 0, 1] = 2.0 * (x * y - z * w)
    out[:, 0, 2] = 2.0 * (x * z + y * w)
    out[:, 1, 0] = 2.0 * (x * y + z * w)
    out[:, 1, 1] = 1.0 - 2.0 * (x * x + z * z)
    out[:, 1, 2] = 2.0 * (y * z - x * w)
    out[:, 2, 0] = 2.0 * (x * z - y * w)
    out[:, 2, 1] = 2.0 * (y * z + x * w)
    out[:, 2, 2] = 1.0 - 2.0 * (x * x + y * y)
    return out


def slerp(q0: np.ndarray, q1: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Spherical linear interpolation between unit quaternions, along the shorter arc.

    ``q(u) = (sin((1 - u) theta) q0 + sin(u theta) q1) / sin(theta)``, where ``q1`` is first
    negated if ``q0 . q1 < 0`` (``q1`` and ``-q1`` are the same rotation; the negation turns the
    long way round into the short one). The rotation then turns at a constant rate about one
    axis, by at most pi in all.

    Args:
        q0: (M, 4) unit quaternions ``(x, y, z, w)`` at ``u = 0``.
        q1: (M, 4) unit quaternions at ``u = 1``.
        u: (M,) fractions in [0, 1].

    Returns:
        (M, 4) unit quaternions.
    """
    q0 = np.asarray(q0, dtype=np.float64)
    q1 = np.asarray(q1, dtype=np.float64)
    u = np.asarray(u, dtype=np.float64)[:, None]
    q1 = q1 * np.where(np.sum(q0 * q1, axis=1, keepdims=True) < 0.0, -1.0, 1.0)
    # theta from both chords keeps its digits near 0 and pi, unlike arccos(q0 . q1).
    theta = 2.0 * np.arctan2(np.linalg.norm(q0 - q1, axis=1), np.linalg.norm(q0 + q1, axis=1))[:, None]
    small = theta < _SMALL_ANGLE
    sin_theta = np.where(small, 1.0, np.sin(theta))
    w0 = np.where(small, 1.0 - u, np.sin((1.0 - u) * theta) / sin_theta)
    w1 = np.where(small, u, np.sin(u * theta) / sin_theta)
    out = w0 * q0 + w1 * q1
    return out / np.linalg.norm(out, axis=1, keepdims=True)
