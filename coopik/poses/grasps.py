"""Grasps fixed on the object: each end-effector's target ``p_k* = p_obj + R_obj g_k`` along the poses.

A grasp is a point ``g_k`` [m] (and, optionally, a gripper rotation ``R_grasp_k``) in the
object frame; end-effector 1 is the master, the others follow. The tracker consumes the
targets as the master's path and, per point, the followers' offsets from it
(:func:`master_and_relative`). The paper's fixed world vector is the case of an object that
never turns (:func:`world_offsets_as_grasps`).
"""

from __future__ import annotations

import numpy as np

from coopik.exceptions import InputError
from coopik.paths.sampling import finite_rows
from coopik.poses.object_poses import ObjectPoses
from coopik.poses.rotations import as_rotations

__all__ = ["as_grasps", "grasp_targets", "world_offsets_as_grasps", "master_and_relative", "gripper_rotations"]


def as_grasps(grasps: object) -> np.ndarray:
    """``grasps`` as an (n_ee, 3) float array of finite points in the object frame.

    Args:
        grasps: an array-like of shape (n_ee >= 1, 3) [m].

    Returns:
        A new (n_ee, 3) float64 array [m].

    Raises:
        InputError: not numbers, another shape, or NaN or infinite values.
    """
    return finite_rows(grasps, "grasps", 3, 1, "n_ee", "an (n_ee, 3) array of points in the object frame [m]")


def grasp_targets(poses: ObjectPoses, grasps: np.ndarray) -> np.ndarray:
    """Every end-effector's target position at every pose: ``p_obj + R_obj g_k``.

    Args:
        poses: the object's M poses.
        grasps: (n_ee, 3) grasp points in the object frame [m], the master's first.

    Returns:
        (M, n_ee, 3) targets in the world frame [m].

    Raises:
        InputError: ``grasps`` is not an (n_ee, 3) array of finite numbers.
    """
    g = as_grasps(grasps)
    return poses.positions[:, None, :] + np.einsum("mij,kj->mki", poses.rotations, g)


def world_offsets_as_grasps(relative: np.ndarray) -> np.ndarray:
    """The paper's fixed world vector as grasps: the master at the object's origin, follower k at ``relative[k-1]``.

    With poses whose rotation is the identity (``from_path(path, rotation=np.eye(3))``) the
    targets of these grasps are the paper's: ``p1* = path`` and ``pk* = p1* + relative[k-1]``.
    A turning object turns the offsets with it; a fixed world vector has no such meaning.

    Args:
        relative: (n_ee - 1, 3) offsets ``p_k* - p_1*`` in the world frame [m] (e.g.
            ``coopik.paper.RELATIVE``), or one (3,) offset for two end-effectors.

    Returns:
        (n_ee, 3) grasps [m]: a zero row, then ``relative``.

    Raises:
        InputError: ``relative`` is not (n, 3) or (3,) finite numbers.
    """
    try:
        rel = np.array(relative, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError("relative must be an (n_ee - 1, 3) array [m]", name="relative") from None
    if rel.shape == (3,):
        rel = rel[None, :]
    if rel.ndim != 2 or rel.shape[1] != 3:
        raise InputError(f"relative must have shape (n_ee - 1, 3), got {rel.shape}", name="relative")
    if not np.all(np.isfinite(rel)):
        raise InputError("relative has NaN or infinite values", name="relative")
    return np.vstack([np.zeros((1, 3)), rel])


def master_and_relative(poses: ObjectPoses, grasps: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The targets as the tracker takes them: the master's path and, per point, the followers' offsets.

    Args:
        poses: the object's M poses.
        grasps: (n_ee, 3) grasp points in the object frame [m], the master's first.

    Returns:
        ``(path, relative)``: the master's (M, 3) targets [m], and the (M, n_ee - 1, 3)
        offsets ``p_k* - p_1* = R_obj (g_k - g_1)`` in the world frame [m] at each point
        (``targets[:, 1:] - targets[:, :1]`` of :func:`grasp_targets`, up to rounding).

    Raises:
        InputError: ``grasps`` is not an (n_ee, 3) array of finite numbers.
    """
    g = as_grasps(grasps)
    master = poses.positions + poses.rotations @ g[0]
    # R (g_k - g_1), not a difference of targets: for R = I it is the paper's vector bit for bit.
    return master, np.einsum("mij,kj->mki", poses.rotations, g[1:] - g[:1])


def gripper_rotations(poses: ObjectPoses, grasp_rotations: np.ndarray) -> np.ndarray:
    """Every gripper's world orientation at every pose: ``R_obj R_grasp_k``.

    Args:
        poses: the object's M poses.
        grasp_rotations: (n_ee, 3, 3) object-from-gripper rotations, the master's first.

    Returns:
        (M, n_ee, 3, 3) world-from-gripper rotations.

    Raises:
        InputError: ``grasp_rotations`` are not proper rotations.
    """
    r = as_rotations(grasp_rotations, "grasp_rotations")
    return np.einsum("mij,kjl->mkil", poses.rotations, r)
