"""The pydantic schema of a task file's sections: robot (one model or a team), task, solver, output.

``task.path`` is the union of the path types registered in :mod:`coopik.paths`, told apart by
its ``type`` key. Numbers are strict (a quoted ``"0.35"`` or a ``true`` is refused) and every
section refuses unknown keys (see :class:`coopik.paths.schema.Spec`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Annotated, Any, Literal

from pydantic import Field, StrictFloat, StrictInt, StrictStr, field_validator

from coopik import paths
from coopik.model.team import BASE_ACCELERATION, BASE_VELOCITY
from coopik.paths.schema import Pair, PositiveReal, Spec, Vec3
from coopik.task.errors import short

__all__ = [
    "RobotSpec",
    "TeamMemberSpec",
    "ObjectSpec",
    "TimingSpec",
    "TaskSpec",
    "SolverSpec",
    "OutputSpec",
    "AnyPath",
    "PATH_TYPES",
]

Limits2 = Annotated[list[PositiveReal], Field(min_length=2, max_length=2)]  # [linear, angular]
AnyPath = paths.spec_union()  # the spec of any registered path type, told apart by `type`
PATH_TYPES: tuple[str, ...] = paths.path_types()


def _xacro_text(value: Any) -> Any:
    # xacro arguments are text; YAML turns `gui: false` or `scale: 2` into bool/number.
    if isinstance(value, Mapping):
        return {
            k: (str(v).lower() if isinstance(v, bool) else str(v) if isinstance(v, (int, float)) else v)
            for k, v in value.items()
        }
    return value


def _yaw(value: Any) -> Any:
    # One message for a wrong yaw: the union below would report one problem per branch of it.
    def heading(v: Any) -> bool:
        return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)

    if value == "tangent" or heading(value):
        return value
    expected = (
        "'tangent' (the object's x axis along the path), one heading [rad] or a list of one heading per point [rad]"
    )
    if isinstance(value, list):
        bad = next((i for i, v in enumerate(value) if not heading(v)), None)
        if bad is None:
            return value
        raise ValueError(f"expected {expected}; item {bad} is {short(value[bad])}, not a finite number")
    raise ValueError(f"expected {expected}")


def _output_dir(value: Any) -> Any:
    if isinstance(value, str) and not value.strip():
        raise ValueError(
            "an empty folder would put the results among the task file's own files; give a folder "
            "(relative to the task file), or leave output.dir out for results/<task name>"
        )
    return value


class _ModelFiles(Spec):
    """What a model file needs besides its path: xacro arguments and package folders."""

    xacro_args: dict[StrictStr, StrictStr] = {}  # xacro argument name -> value
    package_dirs: list[StrictStr] = []  # folders for package:// URIs, relative to the task file

    _text = field_validator("xacro_args", mode="before")(classmethod(lambda cls, v: _xacro_text(v)))


class TeamMemberSpec(_ModelFiles):
    """One entry of ``robot.team``: a robot from its own model, placed in the world."""

    model: StrictStr  # file relative to the task file, example-robot-data name, or a shipped model ("youbot")
    prefix: StrictStr = ""  # put before every link, joint and frame name of this member
    pose: Vec3 = [0.0, 0.0, 0.0]  # x [m], y [m], theta [rad] of the member's root in the world
    base: Literal["fixed", "planar", "floating"] = "fixed"  # planar / floating: a mobile root for a fixed-base model
    # the mobile base's limits when the run is timed (task.timing): [linear, angular]
    base_velocity: Limits2 = list(BASE_VELOCITY)  # [m/s, rad/s]
    base_acceleration: Limits2 = list(BASE_ACCELERATION)  # [m/s^2, rad/s^2]


class RobotSpec(_ModelFiles):
    """The ``robot`` section: one model, or several composed as a team.

    ``model`` names one description (with ``xacro_args`` and ``package_dirs``); ``team`` lists
    several robots, each with its own.
    """

    model: StrictStr | None = None  # file relative to the task file, example-robot-data name, or a shipped model
    team: Annotated[list[TeamMemberSpec], Field(min_length=1)] | None = None  # instead of model: several robots
    end_effectors: list[StrictStr] | None = None  # frame names, master first; default only for a shipped model
    bounds: dict[StrictStr, Pair] = {}  # decision variable name -> [lower, upper] [m or rad]


class ObjectSpec(Spec):
    """The ``task.object`` section: the held object's path and heading, and the grasps on it."""

    path: AnyPath  # type: ignore[valid-type]  # the object's origin [m], any path type
    # "tangent" (its x axis along the path), one heading or one per point [rad], about the world z axis
    yaw: Literal["tangent"] | StrictFloat | StrictInt | list[StrictFloat | StrictInt] = "tangent"
    grasps: Annotated[list[Vec3], Field(min_length=1)]  # [m] in the object frame, one per end-effector, master first
    # {box: [sx, sy, sz]}, {cylinder: {radius, length}} or {mesh: file, scale}, with a pose in the
    # object frame: a collision body (coopik.model.collision.obstacles), checked in coopik.task.goals
    shape: Any = None

    _yaw = field_validator("yaw", mode="before")(classmethod(lambda cls, v: _yaw(v)))


class TimingSpec(Spec):
    """The ``task.timing`` section: time the tracked path within the joints' limits (:func:`coopik.retime`).

    Joint names are checked against the robot's decision variables once it is built
    (:mod:`coopik.task.timing`).
    """

    object_speed: PositiveReal | None = None  # [m/s] cap on the master end-effector's (held object's) speed
    acceleration: dict[StrictStr, PositiveReal] = {}  # [m/s^2 or rad/s^2] per variable; "default": the others
    velocity: dict[StrictStr, PositiveReal] = {}  # [m/s or rad/s] per variable, replacing the model's limit
    rate: PositiveReal = 100.0  # [Hz] samples per second of motion.csv


class TaskSpec(Spec):
    """The ``task`` section: the master's ``path`` and the ``relative`` vectors, or a held ``object``.

    Optional: ``orientation`` targets and ``collision`` avoidance (see :mod:`coopik.task.goals`), and
    ``timing`` (see :class:`TimingSpec`).
    """

    relative: list[Vec3] = []  # [m] p_k* - p_1* in the world frame, one per non-master end-effector
    # "neutral", D numbers or {joint name: value} [m or rad]; checked after validation so that
    # errors can point at the offending item's line (a pydantic union would report every branch).
    initial: Any = "neutral"
    path: AnyPath | None = None  # type: ignore[valid-type]
    object: ObjectSpec | None = None  # instead of path and relative
    # One coopik.goals.Orientation mapping (or null, free) per end-effector, master first; and
    # true, false or a CollisionSettings mapping. Checked after validation (coopik.task.goals),
    # by the settings classes themselves, so that each problem names its entry's field and line.
    orientation: Any = None
    collision: Any = None
    # false, or {angle: [rad], length: [m], <joint name>: [m or rad]}: the largest step between
    # consecutive points (coopik.run.continuity); checked against the robot's joints after validation
    max_step: Any = None
    timing: TimingSpec | None = None  # time the motion and write motion.csv (None: untimed)
    obstacles: Any = None  # shapes fixed in the world ({box: ..., pose: ...}, ...), checked in coopik.task.goals


class SolverSpec(Spec):
    """The ``solver`` section (the algorithm and settings are checked by :mod:`coopik.solvers`)."""

    algorithm: Annotated[StrictStr, Field(min_length=1)] = "hybrid"  # a name of coopik.algorithms()
    seed: Annotated[StrictInt, Field(ge=0)] = 0  # seed of the run's random generator
    planner: Literal["multistart", "greedy"] = "multistart"  # how the path is planned (coopik.track_path)
    settings: dict[StrictStr, Any] = {}  # the solver's settings (lm: restarts, ...; sde: population, F, CR, ...)
    objective: dict[StrictStr, Any] = {}  # coopik.problem.paper_objective.ProblemSettings fields (alpha, beta, ...)


class OutputSpec(Spec):
    """The ``output`` section."""

    dir: StrictStr | None = None  # results folder relative to the task file; None: results/<task name>

    _dir = field_validator("dir", mode="before")(classmethod(lambda cls, v: _output_dir(v)))
