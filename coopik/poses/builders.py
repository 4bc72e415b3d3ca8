"""Object poses built from a path and a heading (:func:`from_path`) or from waypoints (:func:`from_waypoints`)."""

from __future__ import annotations

import numbers
from collections.abc import Sequence

import numpy as np

from coopik.exceptions import InputError
from coopik.paths.sampling import count
from coopik.poses.object_poses import ObjectPoses, as_positions
from coopik.poses.rotations import (
    ROTATION_TOLERANCE,
    as_rotations,
    quaternion_from_rotation,
    rotation_from_quaternion,
    slerp,
)
from coopik.poses.rotations import yaw_rotation as _yaw_rotation

__all__ = ["CLOSURE_TOLERANCE", "tangent_yaw", "from_path", "from_waypoints"]

# A path whose first and last points are this close [m] is closed (the circle, the rose).
CLOSURE_TOLERANCE = 1e-9
# A tangent shorter than this in the xy plane [m] has no direction (a pause, a vertical move).
_STILL = 1e-12


def tangent_yaw(positions: np.ndarray) -> np.ndarray:
    """The heading of a path's tangent in the world xy plane at each point.

    The tangent is the central difference ``p[k+1] - p[k-1]``, one-sided at the two ends. A
    closed path (first and last points within :data:`CLOSURE_TOLERANCE`) is continued across
    its seam instead: both ends take ``p[1] - p[-2]``, so the first and last headings are the
    same direction. A point whose tangent has no xy component (the path pauses or moves
    straight up there) keeps the heading of the nearest point before it, or after it at the
    start. The headings are unwrapped: consecutive values never differ by more than pi, so a
    closed loop ends at its start angle plus 2 pi times its winding number.

    Args:
        positions: (M >= 2, 3) path points [m].

    Returns:
        (M,) yaw angles [rad] from the world x axis, counter-clockwise.

    Raises:
        InputError: fewer than 2 points, or a path that never moves in the xy plane.
    """
    p = as_positions(positions, "positions", minimum=2)
    xy = p[:, :2]
    d = np.empty_like(xy)
    d[1:-1] = xy[2:] - xy[:-2]
    if p.shape[0] > 2 and np.linalg.norm(p[0] - p[-1]) <= CLOSURE_TOLERANCE:
        d[0] = d[-1] = xy[1] - xy[-2]
    else:
        d[0] = xy[1] - xy[0]
        d[-1] = xy[-1] - xy[-2]
    moving = np.linalg.norm(d, axis=1) > _STILL
    if not moving.any():
        raise InputError(
            "the path does not move in the xy plane, so it has no tangent heading; give yaw as a number",
            name="yaw",
        )
    index = np.where(moving, np.arange(p.shape[0]), -1)
    index = np.maximum.accumulate(index)  # the last moving point at or before each
    index[index < 0] = np.flatnonzero(moving)[0]
    d = d[index]
    return np.unwrap(np.arctan2(d[:, 1], d[:, 0]))


def _numbers(value: object, name: str, n: int, what: str, like: str) -> np.ndarray:
    """``value`` as (n,) finite floats, one per point of ``like``; ``what`` says what it must be."""
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be {what}, got {value!r}", name=name) from None
    if arr.shape != (n,):
        raise InputError(f"{name} must have shape ({n},) like {like}, got {arr.shape}", name=name)
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{name} has NaN or infinite values", name=name)
    return arr


def _yaws(yaw: object, positions: np.ndarray) -> np.ndarray:
    """``yaw`` of :func:`from_path` as (M,) angles [rad]."""
    m = positions.shape[0]
    if isinstance(yaw, str):
        if yaw != "tangent":
            raise InputError(f'yaw must be "tangent", a number or {m} numbers [rad], got {yaw!r}', name="yaw")
        return tangent_yaw(positions)
    if isinstance(yaw, bool):
        raise InputError(f"yaw must be a number [rad], got {yaw!r}", name="yaw")
    if isinstance(yaw, numbers.Real):
        yaw = np.full(m, float(yaw))
    return _numbers(yaw, "yaw", m, f'"tangent", a number or {m} numbers [rad]', "the path")


def from_path(
    positions: np.ndarray,
    yaw: str | float | Sequence[float] | np.ndarray = "tangent",
    rotation: np.ndarray | None = None,
) -> ObjectPoses:
    """Poses of an object carried along a path, turned about the world z axis or held fixed.

    Args:
        positions: (M, 3) object positions [m], e.g. ``coopik.paths.rose(200)``.
        yaw: the object's heading about the world z axis [rad]: ``"tangent"`` faces its x axis
            along the path (:func:`tangent_yaw`), a number holds one heading, M numbers give one
            per point.
        rotation: instead of ``yaw``, a fixed (3, 3) world-from-object rotation, or (M, 3, 3) one
            per point. ``np.eye(3)`` keeps the object's axes on the world's (the paper's case, see
            :func:`coopik.poses.world_offsets_as_grasps`).

    Returns:
        The M poses.

    Raises:
        InputError: bad positions, a yaw that is neither ``"tangent"``, a number nor M numbers,
            a tangent on a path without xy motion, a rotation that is not one, or a ``yaw`` given
            with a ``rotation``.
    """
    p = as_positions(positions, "positions")
    if rotation is None:
        return ObjectPoses(p, _yaw_rotation(_yaws(yaw, p)))
    if not (isinstance(yaw, str) and yaw == "tangent"):
        raise InputError("give either yaw or rotation, not both", name="rotation")
    try:
        r = np.array(rotation, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError("rotation must be a (3, 3) or (M, 3, 3) rotation matrix", name="rotation") from None
    if r.shape == (3, 3):
        r = np.broadcast_to(r, (p.shape[0], 3, 3))
    elif r.ndim == 3 and r.shape[0] != p.shape[0]:
        raise InputError(f"rotation has {r.shape[0]} matrices for {p.shape[0]} positions", name="rotation")
    return ObjectPoses(p, as_rotations(r, "rotation"))


def _parameter(p: np.ndarray, rotations: np.ndarray, times: object) -> np.ndarray:
    """The waypoints' parameter: their times [s], or their arc length along the polyline [m]."""
    w = p.shape[0]
    if times is not None:
        s = _numbers(times, "times", w, f"{w} numbers [s]", "the waypoints")
        if np.any(np.diff(s) <= 0.0):
            i = int(np.flatnonzero(np.diff(s) <= 0.0)[0])
            raise InputError(f"times must increase strictly, but times[{i + 1}] <= times[{i}]", name="times")
        return s
    step = np.linalg.norm(np.diff(p, axis=0), axis=1)
    turn = np.max(np.abs(np.diff(rotations, axis=0)), axis=(1, 2))
    # By arc length a turn in place takes no samples: the orientation would jump there.
    fixed = np.flatnonzero((step == 0.0) & (turn > ROTATION_TOLERANCE))
    if fixed.size:
        i = int(fixed[0])
        raise InputError(
            f"waypoints {i} and {i + 1} are at the same position with different orientations; "
            "by arc length the object cannot turn in place, give times",
            name="positions",
        )
    if step.sum() == 0.0:
        raise InputError("the waypoints are all at one position; give times to sample them", name="positions")
    return np.concatenate([[0.0], np.cumsum(step)])


def from_waypoints(
    positions: np.ndarray,
    orientations: np.ndarray | Sequence[float],
    points: int = 200,
    *,
    times: np.ndarray | Sequence[float] | None = None,
) -> ObjectPoses:
    """Poses sampled between waypoint poses: positions on straight lines, orientations by SLERP.

    The ``points`` samples are evenly spaced in the waypoints' parameter, from the first
    waypoint to the last: in arc length along the polyline of positions by default, or in
    time when ``times`` are given (then the object may also turn in place). Between two
    waypoints the position moves linearly and the orientation by SLERP (:func:`coopik.poses.slerp`)
    of their quaternions, at a constant rate about one axis along the shorter arc, so a step of
    more than pi between two rotations turns the other way round. Yaws are interpolated
    linearly instead, which is the same SLERP for steps up to pi and keeps larger turns
    (``[0, 2 pi]`` is one full turn). The first and last samples are the end waypoints; the
    samples in between need not fall on the inner waypoints.

    Args:
        positions: (W >= 2, 3) waypoint positions [m].
        orientations: (W, 3, 3) world-from-object rotations, or (W,) yaws about the world z axis [rad].
        points: M, the number of samples (>= 2).
        times: (W,) strictly increasing waypoint times [s]; None samples by arc length.

    Returns:
        The M poses.

    Raises:
        InputError: bad positions, orientations, points or times; by arc length, waypoints
            that do not move, or two at one position with different orientations.
    """
    p = as_positions(positions, "positions", minimum=2)
    w = p.shape[0]
    m = count(points, "points")
    try:
        given = np.array(orientations, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError("orientations must be (W, 3, 3) rotations or (W,) yaws [rad]", name="orientations") from None
    if given.ndim == 1:
        if given.shape != (w,) or not np.all(np.isfinite(given)):
            raise InputError(f"yaws must be {w} finite numbers [rad], got shape {given.shape}", name="orientations")
        rotations = _yaw_rotation(given)
    else:
        rotations = as_rotations(given, "orientations")
        if rotations.shape[0] != w:
            raise InputError(f"orientations has {rotations.shape[0]} rotations for {w} waypoints", name="orientations")
    s = _parameter(p, rotations, times)
    sample = np.linspace(s[0], s[-1], m)
    seg = np.clip(np.searchsorted(s, sample, side="right") - 1, 0, w - 2)
    length = s[seg + 1] - s[seg]
    u = np.where(length > 0.0, (sample - s[seg]) / np.where(length > 0.0, length, 1.0), 1.0)
    out_p = p[seg] + u[:, None] * (p[seg + 1] - p[seg])
    if given.ndim == 1:
        out_r = _yaw_rotation(given[seg] + u * (given[seg + 1] - given[seg]))
    else:
        q = quaternion_from_rotation(rotations)
        out_r = rotation_from_quaternion(slerp(q[seg], q[seg + 1], u))
    return ObjectPoses(out_p, out_r)
