"""Object-centric tasks: the held object's poses over time and the grasps fixed on it.

A cooperative task can be posed as the pose of the object the robots hold, ``(p_obj, R_obj)``
at each of M points, and one grasp ``g_k`` per end-effector in the object frame. The target
of end-effector k is then ``p_k* = p_obj + R_obj g_k`` (:func:`grasp_targets`); the paper's
fixed world vector between the end-effectors is the case ``R_obj = I`` with grasps
``[0, relative...]`` (:func:`world_offsets_as_grasps`). See ``docs/poses.md``.

- :class:`ObjectPoses` (:mod:`coopik.poses.object_poses`): (M, 3) positions [m] and (M, 3, 3)
  world-from-object rotations, checked;
- builders (:mod:`coopik.poses.builders`): :func:`from_path` (a path and a heading, by default
  the path's tangent) and :func:`from_waypoints` (straight lines and SLERP between waypoint
  poses); :func:`from_csv` and :func:`to_csv` (:mod:`coopik.poses.csv_file`);
- grasps (:mod:`coopik.poses.grasps`): :func:`grasp_targets`, :func:`master_and_relative` (the
  master's path and per-point offsets, as the tracker takes them), :func:`gripper_rotations`;
- rotation helpers (:mod:`coopik.poses.rotations`): yaw, roll-pitch-yaw, quaternions
  ``(x, y, z, w)`` and :func:`slerp`.
"""

from __future__ import annotations

from coopik.poses.builders import CLOSURE_TOLERANCE, from_path, from_waypoints, tangent_yaw
from coopik.poses.csv_file import ORIENTATION_COLUMNS, QUATERNION_NORM_TOLERANCE, from_csv, to_csv
from coopik.poses.grasps import (
    as_grasps,
    grasp_targets,
    gripper_rotations,
    master_and_relative,
    world_offsets_as_grasps,
)
from coopik.poses.object_poses import ObjectPoses
from coopik.poses.rotations import (
    ROTATION_TOLERANCE,
    as_rotations,
    quaternion_from_rotation,
    rotation_from_quaternion,
    rpy_rotation,
    slerp,
    yaw_of,
    yaw_rotation,
)

__all__ = [
    "ObjectPoses",
    "from_path",
    "from_waypoints",
    "tangent_yaw",
    "from_csv",
    "to_csv",
    "grasp_targets",
    "world_offsets_as_grasps",
    "master_and_relative",
    "gripper_rotations",
    "as_grasps",
    "as_rotations",
    "yaw_rotation",
    "rpy_rotation",
    "yaw_of",
    "quaternion_from_rotation",
    "rotation_from_quaternion",
    "slerp",
    "CLOSURE_TOLERANCE",
    "ORIENTATION_COLUMNS",
    "QUATERNION_NORM_TOLERANCE",
    "ROTATION_TOLERANCE",
]
