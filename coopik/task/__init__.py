"""YAML task files: the robot, the path to track, the solver and where results go.

A task file looks like this (every key other than ``robot.model`` and ``task.path.type`` has a
default; unknown keys are rejected)::

    robot:
      model: youbots                 # a .urdf/.xacro path relative to this file, an
                                     # example-robot-data name, or a model shipped with coopik
                                     # ("youbots": the paper's pair; see coopik.model.shipped)
      end_effectors: [mm1_tool, mm2_tool]   # master first; a shipped model has a default
      xacro_args: {}
      package_dirs: []               # relative to this file
      bounds: {}                     # joint name -> [lower, upper] [m or rad]
    task:
      relative: [[0.0, -0.5, 0.0]]   # p_k* - p_1* [m], one per non-master end-effector
      initial: neutral               # or D numbers, or {joint name: value}
      path: {type: circular, points: 200}   # any type of coopik.paths.path_types()
      orientation:                   # optional: one target (or null, free) per end-effector
        - {axis: z, direction: [0.0, -1.0, 0.0]}   # or {rotation: 3x3}; frame: world | object
        - null
      collision: {clearance: 0.02}   # optional: true (the defaults), or srdf:, disabled: pairs
    solver: {algorithm: hybrid, seed: 0, settings: {}, objective: {}}   # hybrid: the default
    output: {dir: results/circular}  # relative to this file

:func:`load_task` validates the file with pydantic and raises :class:`~coopik.exceptions.TaskError`
with the file, the line and the dotted field (``task.path.type``) of every problem, also kept
as the error's ``problems``.

Sizes are limited before anything is allocated: what YAML aliases expand to, to
:data:`coopik.task.loader.MAX_ALIAS_NODES` values, ``task.path.points`` to
:data:`coopik.paths.MAX_POINTS`, a population and ``max_generations`` to the caps of
:mod:`coopik.optimizers.base`, and, once the robot is known (:meth:`Task.initial_x`), the memory
a run of that many points and that population needs to the memory available.

The package: :mod:`~coopik.task.schema` (the sections), :mod:`~coopik.task.taskfile` (the
:class:`Task` and what it resolves to), :mod:`~coopik.task.goals` (``task.orientation``,
``task.collision``, ``task.obstacles`` and ``task.object.shape``), :mod:`~coopik.task.sizes` (a run against the memory available),
:mod:`~coopik.task.loader` (reading YAML) and :mod:`~coopik.task.errors` (problems as fields,
lines and messages). See docs/goals.md for orientation targets and collision avoidance.
"""

from __future__ import annotations

from coopik.paths import CircularPath, CsvPath, RosePath, SinusoidalPath, TrapezoidalPath, WaypointsPath
from coopik.task.errors import line_of as _line_of  # noqa: F401 (coopik.study's errors are built with these two)
from coopik.task.errors import task_error as _task_error  # noqa: F401
from coopik.task.loader import load_task, read_yaml
from coopik.task.schema import PATH_TYPES, OutputSpec, RobotSpec, SolverSpec, TaskSpec, TeamMemberSpec
from coopik.task.taskfile import Task

__all__ = [
    "Task",
    "RobotSpec",
    "TeamMemberSpec",
    "TaskSpec",
    "SolverSpec",
    "OutputSpec",
    "SinusoidalPath",
    "CircularPath",
    "TrapezoidalPath",
    "RosePath",
    "WaypointsPath",
    "CsvPath",
    "PATH_TYPES",
    "load_task",
    "read_yaml",
]
