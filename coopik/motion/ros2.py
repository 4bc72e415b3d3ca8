"""A timed motion for a robot stack: a ROS 2 bag (MCAP storage, rosbags) or JointTrajectory messages as JSON.

Each robot of the model gets its own namespace, its name prefix without separators
(``mm1_`` -> ``/mm1``; a robot without a prefix: ``/robot``). The robots and their parts come
from :func:`coopik.model.joint_groups.joint_groups`: a team's members, or the subtrees of one
model (the youBot pair's ``mm1_`` and ``mm2_``), each with its mobile base (the leading
translations and free turn of its chain, e.g. the youBot's ``base_x``, ``base_y``,
``base_theta`` or a team's ``base: planar`` joint) and its arm joints. Per robot:

- ``/<ns>/joint_trajectory`` (``trajectory_msgs/msg/JointTrajectory``): one message holding
  every sample of the motion for the arm joints, named without the prefix (the robot's own
  names), with positions, velocities, accelerations and ``time_from_start``;
- ``/<ns>/base_path`` (``nav_msgs/msg/Path``, robots with a mobile base): the base frame's pose
  in the ``world`` frame at every sample (forward kinematics of the base's last joint);
- ``/<ns>/joint_states`` (``sensor_msgs/msg/JointState``): one message per sample of the
  motion (its ``rate`` and the solved points' times), stamped with the sample's time.

Times start at 0 (``time_from_start`` and stamps alike) and are rounded to nanoseconds. The
JSON form (:func:`export_json`) holds the JointTrajectory messages only, topic -> message,
the fields as ROS 2 names them.
"""

from __future__ import annotations

import json
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from coopik.exceptions import InputError
from coopik.model.joint_groups import by_robot, joint_groups

if TYPE_CHECKING:
    from coopik.model.robot import CooperativeRobot
    from coopik.motion.trajectory import TimedMotion

__all__ = ["RobotPart", "robot_parts", "trajectory_messages", "export_json", "export_ros2_bag", "WORLD_FRAME"]

WORLD_FRAME = "world"  # the frame_id of the base paths: the model's root, where every robot is placed
_SEPARATORS = "_:-./"


@dataclass(frozen=True)
class RobotPart:
    """One robot of the model as the export names it."""

    namespace: str  # its topics' namespace, e.g. "/mm1"
    prefix: str  # the name prefix its variables share, e.g. "mm1_"
    arm: tuple[int, ...]  # columns of x of its JointTrajectory's joints (every variable but the base's)
    names: tuple[str, ...]  # those joints' names without the prefix
    base_joint: int | None  # Pinocchio joint index (reduced model) whose frame is the base's; None: no mobile base


def _joint_of_column(robot: CooperativeRobot, column: int) -> int:
    """The joint of the reduced model whose variables hold column ``column`` of x."""
    for j, slot in zip(range(1, robot.model.njoints), robot.variables.layout):
        if not slot.how.startswith("mimic") and slot.ix <= column < slot.ix + slot.nv:
            return j
    raise InputError(f"no joint holds column {column} of x", name="column")


def robot_parts(robot: CooperativeRobot) -> list[RobotPart]:
    """The robots of ``robot``'s model as the export names them (see the module's notes)."""
    names = list(robot.joint_names)
    parts = []
    for i, groups in enumerate(by_robot(joint_groups(robot))):
        prefix = groups[0].prefix
        base = [c for g in groups if g.part == "base" for c in g.indices]
        arm = tuple(sorted(c for g in groups if g.part != "base" for c in g.indices))
        key = prefix.strip(_SEPARATORS) or ("robot" if i == 0 else f"robot{i + 1}")
        short = tuple(names[c][len(prefix) :] if names[c].startswith(prefix) else names[c] for c in arm)
        parts.append(RobotPart(f"/{key}", prefix, arm, short, _joint_of_column(robot, max(base)) if base else None))
    return parts


def _stamp(t: float) -> dict[str, int]:
    """``t`` [s] as ROS's ``{sec, nanosec}``, rounded to the nanosecond."""
    ns = int(round(float(t) * 1e9))
    return {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}


def _checked(motion: TimedMotion, robot: CooperativeRobot) -> None:
    if list(motion.joint_names) != list(robot.joint_names):
        raise InputError(
            "the motion's joints are not the robot's decision variables: "
            f"{', '.join(motion.joint_names)} vs {', '.join(robot.joint_names)}",
            name="motion",
        )


def trajectory_messages(motion: TimedMotion, robot: CooperativeRobot) -> dict[str, dict[str, Any]]:
    """``/<ns>/joint_trajectory`` -> its JointTrajectory message as plain data, per robot with arm joints."""
    _checked(motion, robot)
    out = {}
    for part in robot_parts(robot):
        if not part.arm:
            continue
        columns = list(part.arm)
        points = [
            {
                "positions": q,
                "velocities": qd,
                "accelerations": qdd,
                "effort": [],
                "time_from_start": _stamp(t),
            }
            for t, q, qd, qdd in zip(
                motion.t.tolist(),
                motion.q[:, columns].tolist(),
                motion.qd[:, columns].tolist(),
                motion.qdd[:, columns].tolist(),
            )
        ]
        out[f"{part.namespace}/joint_trajectory"] = {
            "header": {"stamp": _stamp(0.0), "frame_id": ""},
            "joint_names": list(part.names),
            "points": points,
        }
    return out


def export_json(motion: TimedMotion, robot: CooperativeRobot, path: str | Path) -> Path:
    """Write the robots' JointTrajectory messages (:func:`trajectory_messages`) as one JSON file at ``path``."""
    path = Path(path)
    try:
        path.write_text(json.dumps(trajectory_messages(motion, robot)))
    except OSError as err:
        raise InputError(f"cannot write {path}: {err}", name="path") from None
    return path


def _base_poses(robot: CooperativeRobot, q: np.ndarray, joint: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """The base frame's position [m] and quaternion (x, y, z, w) in the world at every sample."""
    import pinocchio as pin

    data = robot.model.createData()
    poses = []
    for x in q:
        pin.forwardKinematics(robot.model, data, robot.to_q(x))
        placement = data.oMi[joint]
        poses.append((placement.translation.copy(), pin.Quaternion(placement.rotation).coeffs().copy()))
    return poses


def _bag_messages(motion: TimedMotion, robot: CooperativeRobot, store) -> list[tuple[str, str, list[tuple[int, Any]]]]:
    """``(topic, message type, [(bag time [ns], message), ...])`` of every topic, robot after robot."""
    types = store.types
    time, header = types["builtin_interfaces/msg/Time"], types["std_msgs/msg/Header"]
    duration = types["builtin_interfaces/msg/Duration"]
    point, trajectory = types["trajectory_msgs/msg/JointTrajectoryPoint"], types["trajectory_msgs/msg/JointTrajectory"]
    state, nav_path = types["sensor_msgs/msg/JointState"], types["nav_msgs/msg/Path"]
    pose_stamped, pose = types["geometry_msgs/msg/PoseStamped"], types["geometry_msgs/msg/Pose"]
    position, orientation = types["geometry_msgs/msg/Point"], types["geometry_msgs/msg/Quaternion"]

    def head(t: float, frame: str = "") -> Any:
        return header(stamp=time(**_stamp(t)), frame_id=frame)

    def floats(values) -> np.ndarray:
        return np.ascontiguousarray(values, dtype=np.float64)  # CDR takes float64[] as contiguous arrays

    plain = trajectory_messages(motion, robot)
    ns = [int(round(float(t) * 1e9)) for t in motion.t]
    topics = []
    for part in robot_parts(robot):
        topic = f"{part.namespace}/joint_trajectory"
        if topic in plain:
            points = [
                point(
                    positions=floats(p["positions"]),
                    velocities=floats(p["velocities"]),
                    accelerations=floats(p["accelerations"]),
                    effort=floats([]),
                    time_from_start=duration(**p["time_from_start"]),
                )
                for p in plain[topic]["points"]
            ]
            msg = trajectory(header=head(0.0), joint_names=plain[topic]["joint_names"], points=points)
            topics.append((topic, trajectory.__msgtype__, [(0, msg)]))
            cols = list(part.arm)
            states = [
                (
                    stamp,
                    state(
                        header=head(t), name=list(part.names), position=floats(q), velocity=floats(v), effort=floats([])
                    ),
                )
                for stamp, t, q, v in zip(ns, motion.t, motion.q[:, cols], motion.qd[:, cols])
            ]
            topics.append((f"{part.namespace}/joint_states", state.__msgtype__, states))
        if part.base_joint is not None:
            poses = [
                pose_stamped(
                    header=head(t, WORLD_FRAME),
                    pose=pose(position=position(*p.tolist()), orientation=orientation(*o.tolist())),
                )
                for t, (p, o) in zip(motion.t, _base_poses(robot, motion.q, part.base_joint))
            ]
            msg = nav_path(header=head(0.0, WORLD_FRAME), poses=poses)
            topics.append((f"{part.namespace}/base_path", nav_path.__msgtype__, [(0, msg)]))
    return topics


def export_ros2_bag(motion: TimedMotion, robot: CooperativeRobot, path: str | Path) -> Path:
    """Write ``motion`` as a ROS 2 bag with MCAP storage at ``path`` (a new folder), topics as in the module's notes.

    Raises:
        InputError: ``path`` exists already, or the motion's joints are not the robot's.
    """
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    path = Path(path)
    if path.exists():
        raise InputError(f"{path} exists already; a bag is written to a new folder (remove it or choose another)")
    store = get_typestore(Stores.ROS2_HUMBLE)
    topics = _bag_messages(motion, robot, store)
    try:
        with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
            for topic, msgtype, stamped in topics:
                connection = writer.add_connection(topic, msgtype, typestore=store)
                for stamp, message in stamped:
                    writer.write(connection, stamp, store.serialize_cdr(message, msgtype))
    except BaseException:
        shutil.rmtree(path, ignore_errors=True)  # half a bag would pass for a whole one
        raise
    return path
