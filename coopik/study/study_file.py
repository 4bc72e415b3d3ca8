"""Study files: a YAML grid of task files x algorithms x seeds x solver settings, validated and made into jobs.

A study file (see :func:`load_study_file`) is checked like a task file, each error naming the
file, the line and the dotted field; :func:`study_file_jobs` then builds one
:class:`~coopik.study.GridJob` per task, algorithm, settings and seed, saved to
``out/<task>/<algorithm>/[<settings>/]seed_<s>/``.

The file's keys::

    tasks: [../tasks/circular.yaml]      # task files, relative to this file (at least one)
    algorithms: [sde]                     # default: each task's solver.algorithm
    seeds: [1, 2]                         # or {first: 1, count: 25}; default: each task's solver.seed
    settings: {F: [0.4, 0.5, 0.6], CR: [0.7, 0.9]}   # a list sweeps, a single value is fixed
    points: 20                            # default: each task's task.path.points
    output: {dir: ../../results/sweep}    # relative to this file; default results/<file name> beside it
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any

from coopik.exceptions import InputError, SettingsError, TaskError
from coopik.study.jobs import GridJob, too_many_jobs
from coopik.study.worker import robot_payload

__all__ = ["StudyFile", "load_study_file", "study_file_jobs"]


def _study_models():
    """The pydantic schema of a study file (built on first use: pydantic is imported lazily)."""
    global _MODELS
    if _MODELS is not None:
        return _MODELS
    from typing import Annotated

    from pydantic import BaseModel, ConfigDict, Field, StrictStr

    from coopik.paths.schema import Count

    class _Spec(BaseModel):
        # every section forbids unknown keys: a misspelt key fails loudly instead of being ignored
        model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    class StudyOutputSpec(_Spec):
        """The ``output`` section."""

        dir: StrictStr | None = None  # the study folder, relative to the study file

    class StudyFileSpec(_Spec):
        """A study file: a grid of tasks x algorithms x seeds x settings."""

        tasks: Annotated[list[StrictStr], Field(min_length=1)]
        algorithms: Annotated[list[Annotated[StrictStr, Field(min_length=1)]], Field(min_length=1)] | None = None
        # checked after validation, so that errors point at the item's line (a union reports every branch)
        seeds: Any = None
        settings: dict[StrictStr, Any] = {}
        points: Count | None = None  # at most coopik.paths.MAX_POINTS
        output: StudyOutputSpec = StudyOutputSpec()

    _MODELS = StudyFileSpec
    return _MODELS


_MODELS = None


@dataclass
class StudyFile:
    """A validated study file (see :func:`load_study_file`); the grid's axes, resolved."""

    source: Path  # the file (absolute)
    display: str  # the file as the user named it, for messages
    tasks: list[Any]  # coopik.task.Task, one per entry of `tasks`
    algorithms: list[str] | None  # None: each task's own
    seeds: list[int] | None  # None: each task's own
    settings: dict[str, list[Any]]  # name -> the values swept (one value: fixed), in the file's order
    points: int | None  # points per path (None: each task's own)
    output_dir: Path  # the study folder
    nodes: Any = field(default=None, repr=False)  # the composed YAML, for line numbers

    @property
    def name(self) -> str:
        """The file's name without suffix."""
        return self.source.stem

    def error(self, loc: tuple, message: str) -> TaskError:
        """A :class:`TaskError` naming the file, the line and the dotted field ``loc``."""
        from coopik.task import _line_of, _task_error

        return _task_error(self.display, [(loc, _line_of(self.nodes, loc), message)])


_SCALARS = (bool, int, float, str)


def load_study_file(path: str | Path) -> StudyFile:
    """Read and validate a YAML study file, and load its task files.

    The file's keys: ``tasks`` (task files relative to the study file), ``algorithms``,
    ``seeds`` (a list, or ``{first: S, count: N}``), ``settings`` (solver setting -> a value or
    a list of values to sweep), ``points`` and ``output.dir``. Unknown keys are refused.

    Raises:
        TaskError: the file is missing, not YAML, does not match the schema, or names a task
            file, algorithm or setting that is wrong (each with the file, line and dotted field).
    """
    from coopik.solvers import get_solver, make_solver_settings
    from coopik.task import load_task, read_yaml
    from coopik.task.errors import short, validated

    path = Path(path)
    display = str(path)
    data, root = read_yaml(path, "study")
    spec = validated(_study_models(), data, display, root)

    folder = path.absolute().parent
    output = folder / Path(spec.output.dir).expanduser() if spec.output.dir else folder / "results" / path.stem
    study = StudyFile(path.absolute(), display, [], None, None, {}, spec.points, output, root)

    # tasks: files relative to this one, each loaded (its errors keep their own file and line)
    names: dict[str, int] = {}
    for i, entry in enumerate(spec.tasks):
        file = folder / Path(entry).expanduser()
        try:
            task = load_task(file)
        except TaskError as err:
            raise study.error(("tasks", i), str(err)) from None
        if task.name in names:
            raise study.error(
                ("tasks", i),
                f"two tasks named {task.name!r} (tasks[{names[task.name]}] too): their "
                "results would share a folder; rename one file",
            )
        names[task.name] = i
        study.tasks.append(task)

    if spec.algorithms is not None:
        for i, algorithm in enumerate(spec.algorithms):
            try:
                get_solver(algorithm)
            except SettingsError as err:
                raise study.error(("algorithms", i), str(err)) from None
            if algorithm in spec.algorithms[:i]:
                raise study.error(("algorithms", i), f"{algorithm!r} is listed twice")
        study.algorithms = list(spec.algorithms)

    study.seeds = _study_seeds(study, spec.seeds)

    for name, values in spec.settings.items():
        values = values if isinstance(values, list) else [values]
        many = isinstance(spec.settings[name], list)
        if not values:
            raise study.error(("settings", name), "give a value, or a list of at least one value to sweep")
        for j, value in enumerate(values):
            loc = ("settings", name, j) if many else ("settings", name)
            if not isinstance(value, _SCALARS):
                raise study.error(loc, f"expected a number, text or true/false, got {short(value)}")
            if any(type(v) is type(value) and v == value for v in values[:j]):
                raise study.error(loc, f"{value!r} is listed twice: its jobs would share a folder")
        study.settings[name] = values

    _check_grid_size(study)
    # every setting must exist, and every value be valid, for every algorithm it is combined with
    for task_i, task in enumerate(study.tasks):
        for algorithm in study.algorithms or [task.solver.algorithm]:
            known = [f.name for f in fields(get_solver(algorithm).settings_class)]
            for name, values in study.settings.items():
                if name not in known:
                    raise study.error(
                        ("settings", name),
                        f"{algorithm!r} has no setting {name!r}; its settings: " + ", ".join(k for k in known),
                    )
                for j, value in enumerate(values):
                    try:
                        get_solver(algorithm).check_settings(
                            make_solver_settings(algorithm, **(_task_settings(task, algorithm) | {name: value}))
                        )
                    except (SettingsError, TypeError, ValueError) as err:
                        loc = ("settings", name, j) if isinstance(spec.settings[name], list) else ("settings", name)
                        raise study.error(
                            loc, f"{err} (for {algorithm!r}, with the settings of tasks[{task_i}])"
                        ) from None
    return study


def _check_grid_size(study: StudyFile) -> None:
    """Refuse a grid of more than :data:`~coopik.study.jobs.MAX_JOBS` jobs, at its longest axis."""
    from coopik.task.errors import dotted

    axes = {
        ("tasks",): len(study.tasks),
        ("algorithms",): len(study.algorithms or [None]),
        **{("settings", name): len(values) for name, values in study.settings.items()},
        ("seeds",): len(study.seeds or [None]),
    }
    count = math.prod(axes.values())
    how = " x ".join(f"{n} {dotted(loc)}" for loc, n in axes.items())
    problem = too_many_jobs(count, how)
    if problem is not None:
        raise study.error(max(axes, key=axes.get), problem)


def _study_seeds(study: StudyFile, seeds: Any) -> list[int] | None:
    from coopik.task.errors import short

    def integer(value, loc) -> int:
        if isinstance(value, bool) or not isinstance(value, int) or value < 0:
            raise study.error(loc, f"expected an integer >= 0, got {short(value)}")
        return value

    if seeds is None:
        return None
    if isinstance(seeds, list):
        if not seeds:
            raise study.error(("seeds",), "give at least one seed")
        out = []
        for i, s in enumerate(seeds):
            s = integer(s, ("seeds", i))
            if s in out:
                raise study.error(("seeds", i), f"seed {s} is listed twice")
            out.append(s)
        return out
    if isinstance(seeds, dict):
        unknown = [k for k in seeds if k not in ("first", "count")]
        if unknown:
            raise study.error(("seeds", unknown[0]), f"unknown key {unknown[0]!r}; allowed keys here: first, count")
        if "count" not in seeds:
            raise study.error(("seeds",), "required key 'count' is missing")
        first = integer(seeds.get("first", 0), ("seeds", "first"))
        count = integer(seeds["count"], ("seeds", "count"))
        if count < 1:
            raise study.error(("seeds", "count"), "expected an integer >= 1, got 0")
        problem = too_many_jobs(count, f"{count} seeds")  # before the list of them is made
        if problem is not None:
            raise study.error(("seeds", "count"), problem)
        return list(range(first, first + count))
    raise study.error(("seeds",), f"expected a list of seeds or {{first: S, count: N}}, got {short(seeds)}")


def _task_settings(task, algorithm: str) -> dict:
    """The task's solver settings that apply to ``algorithm`` (all of them when it is the task's own)."""
    from coopik.solvers import get_solver

    values = dict(task.solver.settings)
    if algorithm != task.solver.algorithm:
        known = [f.name for f in fields(get_solver(algorithm).settings_class)]
        values = {k: v for k, v in values.items() if k in known}
    return values


def study_file_jobs(study: StudyFile, out: Path, points: int | None = None) -> list[GridJob]:
    """The jobs of a study file: tasks x algorithms x settings x seeds, in that order.

    Args:
        study: the loaded file.
        out: the study folder.
        points: points per path, overriding the file's ``points`` and the tasks'.

    Raises:
        TaskError: a task's robot, path or initial configuration is wrong (naming the task file's field).
    """
    from coopik.problem.paper_objective import ProblemSettings
    from coopik.solvers import get_solver, make_solver_settings

    points = points if points is not None else study.points
    names = list(study.settings)
    combos = list(itertools.product(*(study.settings[n] for n in names)))
    jobs: list[GridJob] = []
    for i, written in enumerate(study.tasks):
        task = written.with_overrides(points=points)
        try:
            robot = task.build_robot()
            path = task.path_points()
            relative = task.relative_array(robot)
            x0 = task.initial_x(robot)
            objective = ProblemSettings.from_dict(task.solver.objective)
            payload = robot_payload(robot)
        except (SettingsError, InputError) as err:
            raise study.error(("tasks", i), f"{task.source}: {err}") from None
        except TaskError as err:
            raise study.error(("tasks", i), str(err)) from None
        for algorithm in study.algorithms or [task.solver.algorithm]:
            for combo in combos:
                swept = tuple(zip(names, combo))
                try:
                    settings = get_solver(algorithm).check_settings(
                        make_solver_settings(algorithm, **(_task_settings(task, algorithm) | dict(swept)))
                    )
                except (SettingsError, TypeError, ValueError) as err:
                    raise study.error(
                        ("settings",), f"{err} (for {algorithm!r} with {dict(swept)}, tasks[{i}])"
                    ) from None
                for seed in study.seeds or [task.solver.seed]:
                    job = GridJob(
                        task.name,
                        algorithm,
                        seed,
                        swept,
                        path.shape[0],
                        "",
                        path,
                        relative,
                        x0,
                        settings,
                        objective,
                        payload,
                        payload["model_hash"],
                    )
                    folder = out / task.name / algorithm
                    folder = folder / job.label if swept else folder
                    jobs.append(replace(job, folder=str(folder / f"seed_{seed}")))
    return jobs
