"""Executable motion: a tracked path timed within the model's limits, and exported for robot stacks.

:func:`~coopik.motion.timing.retime` times a :class:`~coopik.run.result.TrackingResult` with
TOPP-RA (:mod:`~coopik.motion.limits` gives the limits) into a
:class:`~coopik.motion.trajectory.TimedMotion`; :mod:`~coopik.motion.run_files` writes it into
the run's folder (``motion.csv``), :mod:`~coopik.motion.ros2` as a ROS 2 bag or JSON.
"""
