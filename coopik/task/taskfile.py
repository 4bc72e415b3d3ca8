"""The validated task file (:class:`Task`) and what its sections resolve to: robot, path points, x0.

:func:`validate` turns parsed YAML into a :class:`Task` and checks the rules the schema cannot
say (a model or a team, model files that exist, the shape of ``task.initial``). The methods
that need the robot check the rest (``task.relative`` against its end-effectors, ``task.initial``
against its joints and bounds, and the size of a run against the memory available). Every
failure is a :class:`~coopik.exceptions.TaskError` naming the file, the line and the field.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import yaml
from pydantic import PrivateAttr

from coopik.exceptions import (
    BoundsError,
    CoopikError,
    FrameNotFound,
    InputError,
    JointNotFound,
    SettingsError,
    TaskError,
)
from coopik.model.shipped import SHIPPED, shipped_model
from coopik.paths.schema import Spec
from coopik.run.continuity import step_limits
from coopik.task import goals, initial, timing
from coopik.task.errors import Loc, line_of, task_error, validated
from coopik.task.schema import OutputSpec, RobotSpec, SolverSpec, TaskSpec
from coopik.task.sizes import run_bytes_per_point, run_size_problem

if TYPE_CHECKING:
    from coopik.goals import CollisionSettings, Orientation
    from coopik.model.robot import CooperativeRobot
    from coopik.poses import ObjectPoses

__all__ = ["Task", "validate", "run_bytes_per_point"]


class Task(Spec):
    """A validated task file.

    Build one with :func:`~coopik.task.load_task` (or :meth:`from_dict`). The sections are plain
    attributes (``task.solver.algorithm``, ``task.solver.settings`` ...); the methods resolve what
    depends on the file's folder or on the robot, and raise :class:`TaskError` naming the field at
    fault.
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
        return validate(data, Path(source) if source is not None else Path("<task>"), None)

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
            section = data["task"]["object"] if self.task.object is not None else data["task"]
            section["path"]["points"] = points
        if out is not None:
            data["output"]["dir"] = str(Path(out).expanduser().absolute())
        # No YAML nodes while validating: a bad override's error must not point at a file line.
        new = validate(data, self._source, None, display=self._display, origin="command-line override")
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

        Without ``robot.end_effectors`` a shipped model (:data:`coopik.model.shipped.SHIPPED`) takes its
        default frames.

        Args:
            backend: forward kinematics backend (see :class:`~coopik.CooperativeRobot`).

        Raises:
            TaskError: the model is missing or invalid (``robot.model``), an end-effector frame is
                unknown (``robot.end_effectors``) or the bounds are wrong (``robot.bounds``).
        """
        from coopik.model.robot import CooperativeRobot
        from coopik.model.team import TeamMember

        spec = self.robot
        self._check_model_files()  # the files may have gone since the task was loaded
        end_effectors = spec.end_effectors
        if end_effectors is None:  # _post_check let it through: the model is a shipped one
            end_effectors = list(shipped_model(spec.model).end_effectors)  # type: ignore[union-attr]
        bounds = {k: tuple(v) for k, v in spec.bounds.items()}
        try:
            if spec.team is not None:
                members = [
                    TeamMember(
                        self._model_file(m.model),
                        m.prefix,
                        tuple(m.pose),
                        m.base,
                        m.xacro_args,
                        self._package_dirs(m.package_dirs, ("robot", "team", i, "package_dirs")),
                        base_velocity=tuple(m.base_velocity),
                        base_acceleration=tuple(m.base_acceleration),
                    )
                    for i, m in enumerate(spec.team)
                ]
                return CooperativeRobot.team(members, end_effectors, bounds=bounds, backend=backend)
            package_dirs = self._package_dirs(spec.package_dirs, ("robot", "package_dirs"))
            return CooperativeRobot.load(
                self._model_file(spec.model),  # type: ignore[arg-type]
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
            TaskError: the path's points cannot be made, e.g. its CSV file is missing or malformed
                (``task.path.file``) or its waypoints cannot be resampled (``task.path.waypoints``).
        """
        if self.task.object is not None:
            return self._object_targets()[0]
        return self._generate(self.task.path, ("task", "path"))

    def _generate(self, spec, loc: Loc) -> np.ndarray:
        try:
            return spec.generate(self.folder)
        except InputError as err:
            field = spec.error_field
            raise self._error(loc + ((field,) if field else ()), str(err)) from None

    def object_poses(self) -> ObjectPoses | None:
        """The held object's M poses of ``task.object`` (None for ``task.path``).

        Raises:
            TaskError: as :meth:`path_points`, or a wrong ``task.object.yaw``.
        """
        from coopik import poses

        spec = self.task.object
        if spec is None:
            return None
        positions = self._generate(spec.path, ("task", "object", "path"))
        try:
            return poses.from_path(positions, yaw=spec.yaw)
        except InputError as err:
            raise self._error(("task", "object", "yaw"), str(err)) from None

    def _object_targets(self) -> tuple[np.ndarray, np.ndarray]:
        """``task.object`` as the tracker takes it: the master's path and the per-point offsets."""
        from coopik import poses

        return poses.master_and_relative(self.object_poses(), np.array(self.task.object.grasps, dtype=np.float64))

    @property
    def path_spec(self):
        """The spec of the path in use: ``task.path``, or ``task.object.path``."""
        return self.task.object.path if self.task.object is not None else self.task.path

    def relative_array(self, robot: CooperativeRobot | None = None) -> np.ndarray:
        """``task.relative`` as an (n_ee - 1, 3) array [m]; for a held object, (M, n_ee - 1, 3) per point.

        Args:
            robot: when given, the count must be ``robot.n_ee - 1`` (for ``task.object``, one
                grasp per end-effector).

        Raises:
            TaskError: the count does not match the robot's end-effectors (``task.relative``,
                ``task.object.grasps``).
        """
        if self.task.object is not None:
            grasps = self.task.object.grasps
            if robot is not None and len(grasps) != robot.n_ee:
                raise self._error(
                    ("task", "object", "grasps"),
                    f"expected {robot.n_ee} grasp point(s) in the object frame [m], one per end-effector "
                    f"({', '.join(robot.end_effectors)}), master first; got {len(grasps)}",
                )
            return self._object_targets()[1]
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
        population) fits in the memory available, and that the solver can run on the robot.

        Raises:
            TaskError: a wrong relative count, an unknown joint name, a wrong vector length or a
                value outside ``robot.bounds`` (each names its field), a run too large for the
                memory available (``task.path.points``, ``solver.settings``), or a population
                algorithm on a joint without bounds (``robot.bounds``, naming the joints).
        """
        self.relative_array(robot)
        problem = run_size_problem(self, robot)
        if problem is not None:
            raise self._error(*problem)
        self._check_solver_bounds(robot)
        return initial.initial_vector(self, robot)

    def orientation_targets(self) -> list[Orientation | None] | None:
        """``task.orientation``: one :class:`~coopik.goals.Orientation` (None: free) per end-effector, or None."""
        return goals.orientation_targets(self)

    def collision_settings(self) -> CollisionSettings | bool | None:
        """``task.collision`` as :class:`~coopik.goals.CollisionSettings` (the SRDF's path absolute), False: off, or None: the default."""
        return goals.collision_settings(self)

    def goal_options(self, robot: CooperativeRobot) -> dict[str, Any]:
        """``orientation``, ``collision``, ``max_step``, ``planner`` (and ``obstacles``, ``object_shape`` when given) as ``coopik.track_path`` takes them, checked against ``robot``.

        Raises:
            TaskError: ``task.collision`` names a link the robot does not have, an SRDF that
                cannot be read, or asks for collision avoidance of a robot without collision geometry.
        """
        problems = goals.robot_problems(self, robot)
        if problems:
            raise self._error(*problems[0])
        max_step = self.task.max_step
        try:
            step_limits(robot, max_step)
        except SettingsError as err:
            raise self._error(("task", "max_step"), str(err)) from None
        options = {
            "orientation": self.orientation_targets(),
            "collision": self.collision_settings(),
            "max_step": max_step,
            "planner": self.solver.planner,
        }
        if self.task.obstacles:
            options["obstacles"] = goals.obstacles(self)
        if self.task.object is not None and self.task.object.shape is not None:
            options["object_shape"] = goals.object_shape(self)
        return options

    def timing_options(self, robot: CooperativeRobot) -> dict[str, Any] | None:
        """``task.timing`` as :func:`coopik.retime`'s keyword arguments (None: untimed), checked against ``robot``.

        Raises:
            TaskError: ``task.timing.velocity`` or ``.acceleration`` names an unknown joint.
        """
        problems = timing.timing_problems(self, robot)
        if problems:
            raise self._error(*problems[0])
        return timing.timing_options(self)

    def check(self, robot: CooperativeRobot) -> None:
        """Check everything that depends on the robot (relative count, initial configuration, goals, timing).

        Raises:
            TaskError: as :meth:`relative_array`, :meth:`initial_x`, :meth:`goal_options` and
                :meth:`timing_options`.
        """
        self.relative_array(robot)
        self.initial_x(robot)
        self.goal_options(robot)
        self.timing_options(robot)

    def _check_solver_bounds(self, robot: CooperativeRobot) -> None:
        # A population algorithm draws within the bounds; the solver's own error names no file.
        from coopik.solvers import get_solver

        try:
            solver = get_solver(self.solver.algorithm)
        except CoopikError:
            return  # an unknown algorithm is reported at solver.algorithm by its own check
        unbounded = robot.unbounded()
        try:
            solver.check_robot(robot)
        except BoundsError:
            example = ", ".join(f"{name}: [-3.0, 3.0]" for name in unbounded[:2])
            raise self._error(
                ("robot", "bounds"),
                f"solver.algorithm {solver.name!r} draws its population within the bounds, and "
                f"{', '.join(unbounded)} have none: give each one under robot.bounds (e.g. {{{example}}}), "
                "or use solver.algorithm hybrid or lm, which need none",
            ) from None

    # ---- checks at load -------------------------------------------------------------------

    def _error(self, loc: Loc, message: str) -> TaskError:
        return task_error(self._display, [(loc, line_of(self._nodes, loc), message)])

    def _post_check(self) -> None:
        # Rules pydantic cannot express well: file existence, the shipped models' default
        # end-effectors and the shape of `initial`. Checked at load so that a typo fails before
        # any robot is built.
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
        if self.robot.end_effectors is None and shipped_model(self.robot.model) is None:
            raise self._error(
                ("robot", "end_effectors"),
                "required when robot.model is not a model shipped with coopik "
                f"({', '.join(SHIPPED)}): the end-effector frame names, master first",
            )
        if self.robot.end_effectors is not None and not self.robot.end_effectors:
            raise self._error(("robot", "end_effectors"), "give at least one end-effector frame (the master first)")
        if (self.task.path is None) == (self.task.object is None):
            if self.task.path is None:
                raise self._error(
                    ("task", "path"),
                    "required key 'path' is missing (or give task.object: the held object's path and grasps)",
                )
            raise self._error(("task", "object"), "give either task.path (with task.relative) or task.object, not both")
        if self.task.object is not None and self.task.relative:
            raise self._error(
                ("task", "relative"),
                "with task.object the offsets come from its grasps: leave task.relative out",
            )
        self.task.initial = initial.normalized(self, self.task.initial)
        problems = goals.goal_problems(self)
        if problems:
            raise task_error(self._display, [(loc, line_of(self._nodes, loc), text) for loc, text in problems])

    def _model_file(self, model: str) -> Path | str:
        # A shipped model's name wins; else a file beside the task; else the name as given (an
        # example-robot-data robot), for the robot loader to resolve or refuse.
        if shipped_model(model) is not None:
            return model
        candidate = self.folder / Path(model).expanduser()
        return candidate if candidate.is_file() else model

    def _check_model_files(self) -> None:
        """Raise :class:`TaskError` at ``robot.model`` or ``robot.team[i].model`` for a file that is not there."""
        if self.robot.team is None:
            entries = [(self.robot.model, ("robot", "model"))]
        else:
            entries = [(m.model, ("robot", "team", i, "model")) for i, m in enumerate(self.robot.team)]
        for model, loc in entries:
            path = Path(model)  # type: ignore[arg-type]
            looks_like_file = path.suffix in (".urdf", ".xacro") or len(path.parts) > 1
            if looks_like_file and not isinstance(self._model_file(model), Path):  # type: ignore[arg-type]
                raise self._error(loc, f"robot description file not found: {self.folder / path.expanduser()}")


def validate(
    data: Any, source: Path, nodes: yaml.Node | None, *, display: str | None = None, origin: str | None = None
) -> Task:
    """``data`` (a parsed task file) as a :class:`Task`, with every rule checked that needs no robot.

    Args:
        data: the file's content.
        source: the file; relative paths in the task resolve against its folder.
        nodes: the composed YAML, for the lines of messages (None: no lines).
        display: the file as the user named it, for messages (default: ``source``).
        origin: where the values came from when not the file (e.g. "command-line override"),
            added to each message.

    Raises:
        TaskError: the content is not a mapping, does not match the schema (every problem, each
            with its field and line), or breaks a rule checked at load.
    """
    display = display if display is not None else str(source)
    task = validated(Task, data, display, nodes, origin=origin)
    task._source = source.absolute()
    task._display = display
    task._nodes = nodes
    task._post_check()
    return task
