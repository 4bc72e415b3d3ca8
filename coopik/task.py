"""YAML task files: the robot, the path to track, the solver and where results go.

A task file looks like this (every key other than ``robot.model`` and ``task.path.type`` has a
default; unknown keys are rejected)::

    robot:
      model: youbots                 # a .urdf/.xacro path relative to this file, an
                                     # example-robot-data name, or "youbots" (the shipped pair)
      end_effectors: [mm1_tool, mm2_tool]   # master first
      xacro_args: {}
      package_dirs: []               # relative to this file
      bounds: {}                     # joint name -> [lower, upper] [m or rad]
    task:
      relative: [[0.0, -0.5, 0.0]]   # p_k* - p_1* [m], one per non-master end-effector
      initial: neutral               # or D numbers, or {joint name: value}
      path: {type: circular, points: 200}
    solver: {algorithm: hybrid, seed: 0, settings: {}, objective: {}}   # hybrid: the default
    output: {dir: results/circular}  # relative to this file

:func:`load_task` validates the file with pydantic and raises :class:`~coopik.exceptions.TaskError`
with the file, the line and the dotted field (``task.path.type``) of every problem.

Sizes are limited before anything is allocated: ``task.path.points`` to
:data:`coopik.paths.MAX_POINTS`, a population and ``max_generations`` to the caps of
:mod:`coopik.optimizers.base`, and, once the robot is known (:meth:`Task.initial_x`), the memory
a run of that many points and that population needs to the memory available.
"""

from __future__ import annotations

import math
import numbers
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
import yaml
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    PrivateAttr,
    Strict,
    StrictInt,
    StrictStr,
    ValidationError,
    field_validator,
)

from . import paths
from .exceptions import BoundsError, CoopikError, FrameNotFound, InputError, JointNotFound, SettingsError, TaskError
from .robot import YOUBOT_END_EFFECTORS, CooperativeRobot, youbots_xacro_path
from .team import YOUBOT, TeamMember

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
    "YOUBOTS",
    "load_task",
    "read_yaml",
]

YOUBOTS = "youbots"  # the robot.model value naming the shipped two-youBot description

Loc = tuple[str | int, ...]

# ---- schema ------------------------------------------------------------------------------

# Strict: a quoted "0.35" or a `true` is a typo in a task file, not a number.
Real = Annotated[float, Strict()]
PositiveReal = Annotated[float, Strict(), Field(gt=0.0)]
Vec3 = Annotated[list[Real], Field(min_length=3, max_length=3)]
Pair = Annotated[list[Real], Field(min_length=2, max_length=2)]
Count = Annotated[StrictInt, Field(ge=2, le=paths.MAX_POINTS)]  # the cap: before numpy is asked for memory
Mode = Literal["linear", "arclength"]


class _Spec(BaseModel):
    # Every section forbids unknown keys so that a misspelt key fails loudly instead of being ignored.
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)


def _xacro_text(value: Any) -> Any:
    # xacro arguments are text; YAML turns `gui: false` or `scale: 2` into bool/number.
    if isinstance(value, Mapping):
        return {
            k: (str(v).lower() if isinstance(v, bool) else str(v) if isinstance(v, (int, float)) else v)
            for k, v in value.items()
        }
    return value


class _ModelFiles(_Spec):
    """What a model file needs besides its path: xacro arguments and package folders."""

    xacro_args: dict[StrictStr, StrictStr] = {}  # xacro argument name -> value
    package_dirs: list[StrictStr] = []  # folders for package:// URIs, relative to the task file

    _text = field_validator("xacro_args", mode="before")(classmethod(lambda cls, v: _xacro_text(v)))


class TeamMemberSpec(_ModelFiles):
    """One entry of ``robot.team``: a robot from its own model, placed in the world."""

    model: (
        StrictStr  # file relative to the task file, example-robot-data name, or "youbot" (the project's single youBot)
    )
    prefix: StrictStr = ""  # put before every link, joint and frame name of this member
    pose: Vec3 = [0.0, 0.0, 0.0]  # x [m], y [m], theta [rad] of the member's root in the world
    base: Literal["fixed", "planar", "floating"] = "fixed"  # planar / floating: a mobile root for a fixed-base model


class RobotSpec(_ModelFiles):
    """The ``robot`` section: one model (``model``, with xacro_args and package_dirs) or several
    composed (``team``, each member with its own).
    """

    model: StrictStr | None = None  # file relative to the task file, example-robot-data name, or "youbots"
    team: Annotated[list[TeamMemberSpec], Field(min_length=1)] | None = None  # instead of model: several robots
    end_effectors: list[StrictStr] | None = None  # frame names, master first; default only for "youbots"
    bounds: dict[StrictStr, Pair] = {}  # decision variable name -> [lower, upper] [m or rad]


class SinusoidalPath(_Spec):
    """``task.path`` of type ``sinusoidal`` (reconstruction §5.5, path 1)."""

    type: Literal["sinusoidal"]
    points: Count = 200  # M
    z: Real = paths.DEFAULT_Z  # [m]


class CircularPath(_Spec):
    """``task.path`` of type ``circular`` (reconstruction §5.5, path 2)."""

    type: Literal["circular"]
    points: Count = 200  # M
    z: Real = paths.DEFAULT_Z  # [m]
    center: Pair = [0.6, 0.0]  # [m] (x, y)
    radius: PositiveReal = 0.2  # [m]


class TrapezoidalPath(_Spec):
    """``task.path`` of type ``trapezoidal`` (reconstruction §5.5, path 3)."""

    type: Literal["trapezoidal"]
    points: Count = 200  # M
    z: Real = paths.DEFAULT_Z  # [m]


class RosePath(_Spec):
    """``task.path`` of type ``rose`` (reconstruction §5.5, path 4)."""

    type: Literal["rose"]
    points: Count = 200  # M
    z: Real = paths.DEFAULT_Z  # [m]
    center: Pair = [0.6, 0.0]  # [m] (x, y)
    radius: PositiveReal = 0.2  # [m] petal length


class WaypointsPath(_Spec):
    """``task.path`` of type ``waypoints``: a polyline, optionally resampled."""

    type: Literal["waypoints"]
    waypoints: Annotated[list[Vec3], Field(min_length=2)]  # [m] (x, y, z) each
    points: Count | None = None  # M after resampling; None keeps the waypoints
    mode: Mode = "linear"


class CsvPath(_Spec):
    """``task.path`` of type ``csv``: x, y, z columns [m] read by :func:`coopik.paths.from_csv`."""

    type: Literal["csv"]
    file: StrictStr  # relative to the task file
    points: Count | None = None  # M after resampling; None keeps the file's points
    mode: Mode = "linear"


PathSpec = Annotated[
    SinusoidalPath | CircularPath | TrapezoidalPath | RosePath | WaypointsPath | CsvPath,
    Field(discriminator="type"),
]
_PATH_MODELS: dict[str, type[_Spec]] = {
    "sinusoidal": SinusoidalPath,
    "circular": CircularPath,
    "trapezoidal": TrapezoidalPath,
    "rose": RosePath,
    "waypoints": WaypointsPath,
    "csv": CsvPath,
}
PATH_TYPES: tuple[str, ...] = tuple(_PATH_MODELS)


class TaskSpec(_Spec):
    """The ``task`` section."""

    relative: list[Vec3] = []  # [m] p_k* - p_1* in the world frame, one per non-master end-effector
    # "neutral", D numbers or {joint name: value} [m or rad]; checked after validation so that
    # errors can point at the offending item's line (a pydantic union would report every branch).
    initial: Any = "neutral"
    path: PathSpec


class SolverSpec(_Spec):
    """The ``solver`` section (the algorithm and settings are checked by :mod:`coopik.solvers`)."""

    algorithm: Annotated[StrictStr, Field(min_length=1)] = "hybrid"  # a name of coopik.algorithms()
    seed: Annotated[StrictInt, Field(ge=0)] = 0  # seed of the run's random generator
    settings: dict[StrictStr, Any] = {}  # the solver's settings (lm: restarts, ...; sde: population, F, CR, ...)
    objective: dict[StrictStr, Any] = {}  # coopik.problem.ProblemSettings fields (alpha, beta, ...)


class OutputSpec(_Spec):
    """The ``output`` section."""

    dir: StrictStr | None = None  # results folder relative to the task file; None: results/<task name>


class Task(_Spec):
    """A validated task file.

    Build one with :func:`load_task` (or :meth:`from_dict`). The sections are plain attributes
    (``task.solver.algorithm``, ``task.solver.settings`` ...); the methods resolve what depends on
    the file's folder or on the robot, and raise :class:`TaskError` naming the field at fault.
    """

    robot: RobotSpec
    task: TaskSpec
    solver: SolverSpec = SolverSpec()
    output: OutputSpec = OutputSpec()

    _source: Path = PrivateAttr(default_factory=lambda: Path.cwd() / "<task>")  # absolute path of the file
    _display: str = PrivateAttr(default="<task>")  # the file as the user named it, for messages
    _nodes: yaml.Node | None = PrivateAttr(default=None)  # composed YAML, for line numbers

    # ---- construction ---------------------------------------------------------------------

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], *, source: str | Path | None = None) -> Task:
        """Validate a task given as a mapping (the parsed YAML).

        Args:
            data: the task's content.
            source: the file it stands for; relative paths in the task resolve against its folder
                (default: a file in the current folder).

        Raises:
            TaskError: the content does not match the schema.
        """
        return _validate(data, Path(source) if source is not None else Path("<task>"), None)

    def with_overrides(
        self,
        algorithm: str | None = None,
        seed: int | None = None,
        points: int | None = None,
        out: str | Path | None = None,
    ) -> Task:
        """A copy with command-line overrides applied (None keeps the file's value).

        Args:
            algorithm: ``solver.algorithm``.
            seed: ``solver.seed``.
            points: ``task.path.points`` (for waypoints and CSV paths, the resample count).
            out: the output folder; relative to the current folder, as a command-line path is.

        Raises:
            TaskError: an override is invalid (the message names the field).
        """
        data = self.model_dump()
        if algorithm is not None:
            data["solver"]["algorithm"] = algorithm
        if seed is not None:
            data["solver"]["seed"] = seed
        if points is not None:
            data["task"]["path"]["points"] = points
        if out is not None:
            data["output"]["dir"] = str(Path(out).expanduser().absolute())
        # No YAML nodes while validating: a bad override's error must not point at a file line.
        new = _validate(data, self._source, None, display=self._display, origin="command-line override")
        new._nodes = self._nodes
        return new

    # ---- plain facts ----------------------------------------------------------------------

    @property
    def source(self) -> Path:
        """The task file (absolute)."""
        return self._source

    @property
    def folder(self) -> Path:
        """The folder relative paths in the task resolve against."""
        return self._source.parent

    @property
    def name(self) -> str:
        """The task file's name without suffix, e.g. ``circular``."""
        return self._source.stem

    def output_dir(self) -> Path:
        """The results folder: ``output.dir`` relative to the task file, else ``results/<name>`` beside it."""
        if self.output.dir is None:
            return self.folder / "results" / self.name
        return self.folder / Path(self.output.dir).expanduser()

    # ---- resolved values ------------------------------------------------------------------

    def build_robot(self, *, backend: str = "auto") -> CooperativeRobot:
        """Load the robot of ``robot.model`` with the section's end-effectors, xacro args and bounds.

        Args:
            backend: forward kinematics backend (see :class:`~coopik.CooperativeRobot`).

        Raises:
            TaskError: the model is missing or invalid (``robot.model``), an end-effector frame is
                unknown (``robot.end_effectors``) or the bounds are wrong (``robot.bounds``).
        """
        spec = self.robot
        self._check_model_files()  # the files may have gone since the task was loaded
        end_effectors = spec.end_effectors if spec.end_effectors is not None else list(YOUBOT_END_EFFECTORS)
        bounds = {k: tuple(v) for k, v in spec.bounds.items()}
        try:
            if spec.team is not None:
                members = [
                    TeamMember(
                        self._model_file(m.model, YOUBOT),
                        m.prefix,
                        tuple(m.pose),
                        m.base,
                        m.xacro_args,
                        self._package_dirs(m.package_dirs, ("robot", "team", i, "package_dirs")),
                    )
                    for i, m in enumerate(spec.team)
                ]
                return CooperativeRobot.team(members, end_effectors, bounds=bounds, backend=backend)
            package_dirs = self._package_dirs(spec.package_dirs, ("robot", "package_dirs"))
            return CooperativeRobot.load(
                self._model_file(spec.model, YOUBOTS),
                end_effectors,
                spec.xacro_args,
                package_dirs,
                bounds=bounds,
                backend=backend,
            )
        except FrameNotFound as err:
            raise self._error(("robot", "end_effectors"), str(err)) from None
        except (JointNotFound, BoundsError) as err:
            raise self._error(("robot", "bounds"), str(err)) from None
        except CoopikError as err:
            raise self._error(("robot", "team" if spec.team is not None else "model"), str(err)) from None

    def _package_dirs(self, folders: list[str], loc: Loc) -> list[Path]:
        out = []
        for i, folder in enumerate(folders):
            resolved = self.folder / Path(folder).expanduser()
            if not resolved.is_dir():
                raise self._error(loc + (i,), f"folder not found: {resolved}")
            out.append(resolved)
        return out

    def path_points(self) -> np.ndarray:
        """The master end-effector's reference path, (M, 3) [m].

        Raises:
            TaskError: the CSV file is missing or malformed, or the waypoints cannot be resampled.
        """
        spec = self.task.path
        try:
            if isinstance(spec, (CircularPath, RosePath)):
                return paths.get(spec.type)(spec.points, z=spec.z, center=tuple(spec.center), radius=spec.radius)
            if isinstance(spec, (SinusoidalPath, TrapezoidalPath)):
                return paths.get(spec.type)(spec.points, z=spec.z)
            if isinstance(spec, WaypointsPath):
                return paths.waypoints(spec.waypoints, spec.points, mode=spec.mode)
            return paths.from_csv(self.folder / Path(spec.file).expanduser(), spec.points, spec.mode)
        except InputError as err:
            field = {"waypoints": "waypoints", "csv": "file"}.get(spec.type)
            raise self._error(("task", "path") + ((field,) if field else ()), str(err)) from None

    def relative_array(self, robot: CooperativeRobot | None = None) -> np.ndarray:
        """``task.relative`` as an (n_ee - 1, 3) array [m].

        Args:
            robot: when given, the count must be ``robot.n_ee - 1``.

        Raises:
            TaskError: the count does not match the robot's end-effectors (``task.relative``).
        """
        rel = np.array(self.task.relative, dtype=np.float64).reshape(-1, 3)
        if robot is not None and rel.shape[0] != robot.n_ee - 1:
            others = ", ".join(robot.end_effectors[1:]) or "none"
            raise self._error(
                ("task", "relative"),
                f"expected {robot.n_ee - 1} vector(s) p_k* - p_1* [m], one per non-master end-effector "
                f"(the robot's are: {others}), got {rel.shape[0]}",
            )
        return rel

    def initial_x(self, robot: CooperativeRobot) -> np.ndarray:
        """The initial decision vector x0 (D,) for ``robot``.

        ``neutral`` is the model's neutral configuration (clipped into the bounds); a mapping sets
        the named joints and leaves the others neutral. Also checks ``task.relative`` against the
        robot's end-effectors, and that a run of ``task.path.points`` points (and of the solver's
        population) fits in the memory available.

        Raises:
            TaskError: a wrong relative count, an unknown joint name, a wrong vector length or a
                value outside ``robot.bounds`` (each names its field), or a run too large for the
                memory available (``task.path.points``, ``solver.settings``).
        """
        self.relative_array(robot)
        self._check_run_size(robot)
        init = self.task.initial
        lower, upper = robot.bounds
        x = robot.neutral
        where: dict[int, Loc] = {}  # decision-variable index -> the field that set it
        if isinstance(init, list):
            if len(init) != robot.dof:
                raise self._error(
                    ("task", "initial"),
                    f"expected {robot.dof} numbers, one per decision variable "
                    f"({', '.join(robot.joint_names)}), got {len(init)}",
                )
            x = np.array(init, dtype=np.float64)
            where = {i: ("task", "initial", i) for i in range(robot.dof)}
        elif isinstance(init, dict):
            unknown = [name for name in init if name not in robot.joint_names]
            if unknown:
                raise self._error(
                    ("task", "initial", unknown[0]),
                    f"unknown joint {unknown[0]!r}; robot.joint_names are: {', '.join(robot.joint_names)}",
                )
            for name, value in init.items():
                i = robot.joint_names.index(name)
                x[i] = value
                where[i] = ("task", "initial", name)
        outside = np.flatnonzero((x < lower) | (x > upper))
        if outside.size:
            i = int(outside[0])
            raise self._error(
                where.get(i, ("task", "initial")),
                f"{float(x[i])!r} for joint {robot.joint_names[i]} is outside its bounds "
                f"[{float(lower[i])!r}, {float(upper[i])!r}] (robot.bounds)",
            )
        return x

    def check(self, robot: CooperativeRobot) -> None:
        """Check everything that depends on the robot (relative count and initial configuration).

        Raises:
            TaskError: as :meth:`relative_array` and :meth:`initial_x`.
        """
        self.relative_array(robot)
        self.initial_x(robot)

    # ---- sizes ----------------------------------------------------------------------------

    def _check_run_size(self, robot: CooperativeRobot) -> None:
        """Refuse a run whose arrays cannot fit in the memory available, before any is allocated.

        Per point a tracked run keeps x, errors, positions and seven scalars (copied while a chunk
        is appended: twice), the targets and the path's text in summary.json: about
        :func:`_run_bytes_per_point` bytes. A CSV path without ``points`` is bounded by
        :data:`coopik.paths.MAX_POINTS` as it is read.
        """
        spec = self.task.path
        count = spec.points
        if count is None and isinstance(spec, WaypointsPath):
            count = len(spec.waypoints)
        if count is not None:
            need = count * _run_bytes_per_point(robot.dof, robot.n_ee)
            if need >= 2**26 and (available := paths.available_memory()) is not None and need > available:
                raise self._error(
                    ("task", "path", "points"),
                    f"a run of {count} points for {robot.dof} variables and {robot.n_ee} end-effectors needs about "
                    f"{paths._bytes_text(need)} of memory, more than the {paths._bytes_text(available)} available; "
                    "track fewer points",
                )
        population = self._population_settings()
        if population is not None:
            from .optimizers.base import check_memory

            try:
                check_memory(*population, robot.dof)
            except SettingsError as err:
                raise self._error(("solver", "settings"), str(err)) from None

    def _population_settings(self):
        """``(optimizer, settings)`` of the population search the task's solver runs, or None.

        Settings that do not validate are left for the solver to report (with their field).
        """
        from .optimizers import get, make_settings, names

        algorithm, values = self.solver.algorithm, dict(self.solver.settings)
        if algorithm not in names():
            if algorithm != "hybrid" or not isinstance(values.get("global_settings", {}), dict):
                return None
            algorithm, values = values.get("global_algorithm", "sde"), values.get("global_settings", {})
        try:
            return get(algorithm), make_settings(algorithm, **values)
        except (CoopikError, TypeError, ValueError):
            return None

    # ---- errors ---------------------------------------------------------------------------

    def _error(self, loc: Loc, message: str) -> TaskError:
        return _task_error(self._display, [(loc, _line_of(self._nodes, loc), message)])

    def _post_check(self) -> None:
        # Rules pydantic cannot express well: file existence, the youBot-only default and the
        # shape of `initial`. Checked at load so that a typo fails before any robot is built.
        if (self.robot.model is None) == (self.robot.team is None):
            raise self._error(
                ("robot",),
                "give either robot.model (one description) or robot.team (several), not "
                + ("both" if self.robot.model is not None else "neither"),
            )
        if self.robot.team is not None and (self.robot.xacro_args or self.robot.package_dirs):
            raise self._error(
                ("robot", "xacro_args" if self.robot.xacro_args else "package_dirs"),
                "with robot.team, give xacro_args and package_dirs per member",
            )
        self._check_model_files()
        if self.robot.end_effectors is None and self.robot.model != YOUBOTS:
            raise self._error(
                ("robot", "end_effectors"),
                f"required when robot.model is not {YOUBOTS!r}: the end-effector frame names, master first",
            )
        if self.robot.end_effectors is not None and not self.robot.end_effectors:
            raise self._error(("robot", "end_effectors"), "give at least one end-effector frame (the master first)")
        self.task.initial = self._normalized_initial(self.task.initial)

    def _model_file(self, model: str, shipped: str) -> Path | str:
        # A file beside the task wins; a bare name that is no file is an example-robot-data robot
        # (or the shipped youBot model, kept as its name)
        if model == YOUBOTS and shipped == YOUBOTS:
            return youbots_xacro_path()
        if model == shipped:
            return model
        candidate = self.folder / Path(model).expanduser()
        return candidate if candidate.is_file() else model

    def _check_model_files(self) -> None:
        """Raise :class:`TaskError` at ``robot.model`` or ``robot.team[i].model`` for a file that is not there."""
        if self.robot.team is None:
            entries = [(self.robot.model, YOUBOTS, ("robot", "model"))]
        else:
            entries = [(m.model, YOUBOT, ("robot", "team", i, "model")) for i, m in enumerate(self.robot.team)]
        for model, shipped, loc in entries:
            path = Path(model)
            looks_like_file = path.suffix in (".urdf", ".xacro") or len(path.parts) > 1
            if looks_like_file and not isinstance(self._model_file(model, shipped), Path):
                raise self._error(loc, f"robot description file not found: {self.folder / path.expanduser()}")

    def _normalized_initial(self, init: Any) -> Any:
        expected = "'neutral', a list of numbers (one per decision variable) or a mapping joint name -> number"
        if isinstance(init, str):
            if init != "neutral":
                raise self._error(("task", "initial"), f"expected {expected}, got {init!r}")
            return init
        if isinstance(init, list):
            return [self._initial_number(v, ("task", "initial", i)) for i, v in enumerate(init)]
        if isinstance(init, dict):
            out = {}
            for name, value in init.items():
                if not isinstance(name, str):
                    raise self._error(("task", "initial", name), f"joint names must be text, got {name!r}")
                out[name] = self._initial_number(value, ("task", "initial", name))
            return out
        raise self._error(("task", "initial"), f"expected {expected}, got {init!r}")

    def _initial_number(self, value: Any, loc: Loc) -> float:
        if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
            raise self._error(loc, f"expected a finite number [m or rad], got {value!r}")
        return float(value)


def _run_bytes_per_point(dof: int, n_ee: int) -> int:
    """Memory a tracked run keeps per path point [bytes] (an estimate; about 750 for the youBot pair).

    x, errors, positions and seven per-point values (twice: a chunk's append copies them), the
    path, the targets and the point's seed, and the point's share of summary.json's text.
    """
    return 16 * (dof + 4 * n_ee + 7) + 8 * (3 * n_ee + 4) + 256


# ---- validation and messages -------------------------------------------------------------


def _dotted(loc: Loc) -> str:
    out = ""
    for elem in loc:
        if isinstance(elem, int):
            out += f"[{elem}]"
        else:
            out += ("." if out else "") + str(elem)
    return out or "<top level>"


def _line_of(root: yaml.Node | None, loc: Loc) -> int | None:
    """1-based line of the deepest node of ``loc`` present in the YAML (None if none is)."""
    if root is None:
        return None
    node: yaml.Node = root
    found: yaml.Node | None = None
    for elem in loc:
        if isinstance(node, yaml.MappingNode):
            match = next(
                ((k, v) for k, v in node.value if isinstance(k, yaml.ScalarNode) and k.value == str(elem)), None
            )
            if match is None:
                break
            # The key's line: for a block value (a nested mapping or list) that is where it starts.
            found, node = match
        elif isinstance(node, yaml.SequenceNode) and isinstance(elem, int) and 0 <= elem < len(node.value):
            node = node.value[elem]
            found = node
        else:
            break
    return found.start_mark.line + 1 if found is not None else None


def _task_error(display: str, problems: list[tuple[Loc, int | None, str]]) -> TaskError:
    def where(loc: Loc, line: int | None) -> str:
        return (f"line {line}: " if line is not None else "") + _dotted(loc)

    if len(problems) == 1:
        loc, line, message = problems[0]
        text = f"{display}" + (f", line {line}" if line is not None else "") + f": {_dotted(loc)}: {message}"
    else:
        text = f"{display}: {len(problems)} problems:\n" + "\n".join(
            f"  {where(loc, line)}: {message}" for loc, line, message in problems
        )
    err = TaskError(text)
    # Kept on the error so that callers (the CLI, tests) need not parse the message.
    err.problems = [(_dotted(loc), line, message) for loc, line, message in problems]  # type: ignore[attr-defined]
    return err


def _keys_at(raw_loc: Loc) -> list[str] | None:
    """The keys the schema allows at ``raw_loc`` (a pydantic location, union tags included)."""
    cls: Any = Task
    i = 0
    while i < len(raw_loc):
        elem = raw_loc[i]
        if not (isinstance(cls, type) and issubclass(cls, BaseModel)) or elem not in cls.model_fields:
            return None
        if cls is TaskSpec and elem == "path":
            if i + 1 >= len(raw_loc) or raw_loc[i + 1] not in _PATH_MODELS:
                return None
            cls = _PATH_MODELS[str(raw_loc[i + 1])]
            i += 2
            continue
        cls = cls.model_fields[elem].annotation
        i += 1
    if isinstance(cls, type) and issubclass(cls, BaseModel):
        return list(cls.model_fields)
    return None


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _describe(error: Mapping[str, Any]) -> tuple[Loc, str]:
    """A pydantic error as (location in the file, message saying what was expected)."""
    raw: Loc = tuple(error["loc"])
    loc = raw
    # A discriminated union puts the tag in the location (task.path.<type>.points); the file has no such key.
    if len(raw) >= 3 and raw[:2] == ("task", "path") and raw[2] in _PATH_MODELS:
        loc = raw[:2] + raw[3:]
    kind = error["type"]
    valid = ", ".join(PATH_TYPES)
    if kind == "union_tag_invalid":
        return loc + ("type",), f"unknown path type {error['ctx']['tag']!r}; expected one of: {valid}"
    if kind == "union_tag_not_found":
        return loc + ("type",), f"required key 'type' is missing; expected one of: {valid}"
    if kind == "extra_forbidden":
        allowed = _keys_at(raw[:-1])
        hint = f"; allowed keys here: {', '.join(allowed)}" if allowed else ""
        return loc, f"unknown key {loc[-1]!r}{hint}"
    if kind == "missing":
        return loc, f"required key {loc[-1]!r} is missing"
    if kind == "less_than_equal" and loc[-1:] == ("points",):
        return (
            loc,
            f"must be at most {paths.MAX_POINTS} points (coopik.paths.MAX_POINTS), got {_short(error.get('input'))}",
        )
    if kind in ("too_short", "too_long"):
        ctx = error.get("ctx", {})
        bound = "at least" if kind == "too_short" else "at most"
        limit = ctx.get("min_length" if kind == "too_short" else "max_length")
        return loc, f"expected {bound} {limit} items, got {ctx.get('actual_length')}: {_short(error.get('input'))}"
    if kind in ("model_type", "model_attributes_type", "dict_type"):
        return loc, f"expected a mapping (key: value), got {_short(error.get('input'))}"
    return loc, f"{error['msg']}, got {_short(error.get('input'))}"


def _validate(
    data: Any, source: Path, nodes: yaml.Node | None, *, display: str | None = None, origin: str | None = None
) -> Task:
    display = display if display is not None else str(source)
    if not isinstance(data, Mapping):
        kind = "nothing" if data is None else type(data).__name__
        raise TaskError(
            f"{display}: the top level must be a mapping with the keys {', '.join(Task.model_fields)}, got {kind}"
        )
    try:
        task = Task.model_validate(data)
    except ValidationError as exc:
        problems = []
        for error in exc.errors(include_url=False):
            loc, message = _describe(error)
            if origin:
                message += f" (from the {origin})"
            problems.append((loc, _line_of(nodes, loc), message))
        raise _task_error(display, problems) from None
    task._source = source.absolute()
    task._display = display
    task._nodes = nodes
    task._post_check()
    return task


def _duplicate_keys(node: yaml.Node | None, seen: set[int] | None = None) -> tuple[str, int] | None:
    # safe_load keeps the last of two equal keys silently; in a task file that hides a mistake.
    seen = set() if seen is None else seen
    if node is None or id(node) in seen:  # aliases can share nodes
        return None
    seen.add(id(node))
    if isinstance(node, yaml.MappingNode):
        keys: set[str] = set()
        for k, v in node.value:
            if isinstance(k, yaml.ScalarNode):
                if k.value in keys:
                    return k.value, k.start_mark.line + 1
                keys.add(k.value)
            found = _duplicate_keys(v, seen)
            if found:
                return found
    elif isinstance(node, yaml.SequenceNode):
        for item in node.value:
            found = _duplicate_keys(item, seen)
            if found:
                return found
    return None


class _TaskLoader(yaml.SafeLoader):
    """SafeLoader that also reads YAML 1.2 floats such as ``1e-4`` (YAML 1.1 wants ``1.0e-4``)."""


_TaskLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


def read_yaml(path: Path, kind: str) -> tuple[Any, yaml.Node | None]:
    """The data of a YAML file and its composed nodes (with line marks, for messages).

    Args:
        path: the file.
        kind: what it is, for messages ("task", "study").

    Raises:
        TaskError: the file is missing or unreadable, not YAML (with the line and column), or
            repeats a key in a mapping.
    """
    display = str(path)
    if not path.is_file():
        raise TaskError(f"{display}: {kind} file not found" + (" (it is a folder)" if path.is_dir() else ""))
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as err:
        raise TaskError(f"{display}: cannot read the {kind} file: {err}") from None
    # One parse gives both the nodes (with line marks, for messages) and the data.
    loader = _TaskLoader(text)
    try:
        root = loader.get_single_node()
        data = loader.construct_document(root) if root is not None else None
    except yaml.MarkedYAMLError as err:
        mark = err.problem_mark or err.context_mark
        line = f", line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = "; ".join(str(p) for p in (err.context, err.problem) if p)
        raise TaskError(f"{display}{line}: YAML syntax error: {problem}") from None
    except yaml.YAMLError as err:
        raise TaskError(f"{display}: YAML syntax error: {err}") from None
    finally:
        loader.dispose()
    duplicate = _duplicate_keys(root)
    if duplicate:
        raise TaskError(f"{display}, line {duplicate[1]}: key {duplicate[0]!r} appears twice in the same mapping")
    return data, root


def load_task(path: str | Path) -> Task:
    """Read and validate a YAML task file.

    Args:
        path: the task file; relative paths inside it resolve against its folder.

    Returns:
        The validated :class:`Task`.

    Raises:
        TaskError: the file is missing, unreadable, empty, not YAML (with the line), not a
            mapping, or does not match the schema (file, line and dotted field of each problem).
    """
    path = Path(path)
    data, root = read_yaml(path, "task")
    if data is None:
        raise TaskError(
            f"{path}: the task file is empty; expected a mapping with the keys {', '.join(Task.model_fields)}"
        )
    return _validate(data, path, root, display=str(path))
