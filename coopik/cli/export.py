"""``coopik export``: a results folder's timed motion as a ROS 2 bag (MCAP) or as JointTrajectory JSON.

The motion is the folder's ``motion.csv`` (written by ``coopik track`` for a task with
``task.timing``); a folder without one is timed here with :func:`coopik.retime`'s defaults, and
stderr says so. See :mod:`coopik.motion.ros2` for the topics and messages.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

from coopik.exceptions import InputError

__all__ = ["FORMATS", "add_parser", "run"]

FORMATS = ("ros2-bag", "json")


def add_parser(sub) -> argparse.ArgumentParser:
    """Add the ``export`` command to ``coopik``'s subcommands ``sub``."""
    p = sub.add_parser(
        "export",
        help="export a run's timed motion as a ROS 2 bag (MCAP) or JointTrajectory JSON",
        description="Write a results folder's timed motion (motion.csv; timed with the defaults when missing) "
        "per robot: /<robot>/joint_trajectory (trajectory_msgs/JointTrajectory), /<robot>/base_path "
        "(nav_msgs/Path, for a mobile base) and /<robot>/joint_states (sensor_msgs/JointState), as a ROS 2 "
        "bag with MCAP storage, or the JointTrajectory messages as one JSON file.",
    )
    p.add_argument("results", help="a results folder written by `coopik track`")
    p.add_argument("--format", required=True, choices=FORMATS, help="ros2-bag (a new folder) or json (a file)")
    p.add_argument("--out", required=True, help="the bag folder (must not exist) or the JSON file to write")
    return p


def run(args) -> int:
    """Export the run of ``args.results``; returns the exit status (0).

    Raises:
        InputError: the folder does not exist, or the bag's folder does.
        ResultsError: the folder holds no readable run, or its ``motion.csv`` is malformed.
    """
    from coopik.motion.ros2 import export_json, export_ros2_bag
    from coopik.motion.trajectory import MOTION, TimedMotion
    from coopik.run.result import ResultsWarning, TrackingResult

    folder = Path(args.results)
    if not folder.is_dir():
        raise InputError(f"no such results folder: {folder}", name="results")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ResultsWarning)  # a partial run is refused by retime, or timed already
        result = TrackingResult.load(folder)
    if (folder / MOTION).is_file():
        motion = TimedMotion.read_csv(folder / MOTION)
    else:
        from coopik.motion.timing import retime

        print(f"note: {folder} has no {MOTION}; timing it with coopik.retime's defaults", file=sys.stderr)
        motion = retime(result)
    robot = result.robot()
    out = (
        export_ros2_bag(motion, robot, args.out) if args.format == "ros2-bag" else export_json(motion, robot, args.out)
    )
    print(f"wrote {out} ({args.format}, {motion.duration:.3f} s, {motion.t.size} samples)")
    return 0
