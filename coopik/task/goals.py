"""A task file's goals: ``task.orientation``, ``task.collision``, ``task.obstacles``, ``task.object.shape``.

``task.orientation`` lists one target (or null, free) per end-effector, master first, each a
mapping of :class:`coopik.goals.Orientation`'s fields; ``task.collision`` is ``true`` (the
defaults), ``false`` (off), absent or null (the default: on where the model has collision
geometry, off for the paper's population algorithms, :func:`coopik.goals.collision_default`)
or a mapping of :class:`coopik.goals.CollisionSettings`'s fields, its ``srdf`` relative to the
task file. ``task.obstacles`` lists shapes fixed in the world and ``task.object.shape`` is the
held object's (:class:`coopik.Obstacle` entries, mesh files relative to the task file).
:func:`goal_problems` lists what is wrong with them as ``(location, message)`` pairs;
:func:`orientation_targets`, :func:`collision_settings`, :func:`obstacles` and
:func:`object_shape` give the values ``coopik.track_path`` and ``coopik.track_object`` take.
"""

from __future__ import annotations

import numbers
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from coopik.exceptions import CoopikError, FrameNotFound, InputError, SettingsError
from coopik.goals import CollisionSettings, Orientation, as_collision, resolve_goals
from coopik.model.collision.obstacles import OBJECT_SHAPES, SHAPES, Obstacle
from coopik.task.errors import Loc, short

if TYPE_CHECKING:
    from coopik.model.robot import CooperativeRobot
    from coopik.task.taskfile import Task

__all__ = [
    "goal_problems",
    "robot_problems",
    "orientation_targets",
    "collision_settings",
    "obstacles",
    "object_shape",
]

_NUMBER_KEYS = ("axis", "direction", "rotation")  # keys whose lists must hold plain numbers
_COLLISION_FIELDS = ("collision", "clearance", "srdf", "disabled")  # a SettingsError's field that is collision's


def _is_number(value: Any) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def _non_number(value: Any, loc: Loc) -> tuple[Loc, Any] | None:
    """The location and value of the first leaf of a nested list that is not a number (a quoted '0.3', a true)."""
    if isinstance(value, list):
        for i, item in enumerate(value):
            found = _non_number(item, loc + (i,))
            if found is not None:
                return found
        return None
    return None if _is_number(value) else (loc, value)


def _orientation_problems(raw: Any, n_ee: int, has_object: bool) -> list[tuple[Loc, str]]:
    here: Loc = ("task", "orientation")
    if not isinstance(raw, list):
        return [(here, f"expected a list of one target (or null, free) per end-effector ({n_ee}), got {short(raw)}")]
    if len(raw) != n_ee:
        return [
            (
                here,
                f"expected {n_ee} entries, one target (or null, free) per end-effector, master first; got {len(raw)}",
            )
        ]
    problems: list[tuple[Loc, str]] = []
    for i, entry in enumerate(raw):
        loc = here + (i,)
        if entry is None:
            continue
        if not isinstance(entry, Mapping):
            problems.append((loc, f"expected a mapping (axis and direction, or rotation) or null, got {short(entry)}"))
            continue
        lists = [key for key in _NUMBER_KEYS if isinstance(entry.get(key), list)]
        bad = next((found for key in lists if (found := _non_number(entry[key], loc + (key,))) is not None), None)
        if bad is not None:
            problems.append((bad[0], f"expected a number (a quoted '0.3' or a true is not one), got {bad[1]!r}"))
            continue
        try:
            target = Orientation.from_dict(dict(entry))
        except SettingsError as err:
            problems.append((loc + ((err.field,) if err.field else ()), str(err)))
            continue
        if target.frame == "object" and not has_object:
            problems.append((loc + ("frame",), "frame 'object' needs a held object (task.object); use frame 'world'"))
    return problems


def _collision_problems(raw: Any, folder: Path) -> list[tuple[Loc, str]]:
    here: Loc = ("task", "collision")
    if isinstance(raw, Mapping):
        disabled = raw.get("disabled", [])
        if not isinstance(disabled, list):
            return [(here + ("disabled",), f"expected a list of [link_a, link_b] pairs, got {short(disabled)}")]
        for i, pair in enumerate(disabled):
            if not (isinstance(pair, list) and len(pair) == 2 and all(isinstance(n, str) for n in pair)):
                return [(here + ("disabled", i), f"expected a pair of link names [link_a, link_b], got {short(pair)}")]
        srdf = raw.get("srdf")
        if srdf is not None:
            if not isinstance(srdf, str):
                return [
                    (here + ("srdf",), f"expected an SRDF file path (relative to the task file), got {short(srdf)}")
                ]
            if not (folder / Path(srdf).expanduser()).is_file():
                return [(here + ("srdf",), f"SRDF file not found: {folder / Path(srdf).expanduser()}")]
    elif raw is not None and not isinstance(raw, bool):
        return [
            (here, f"expected true (the defaults), false or a mapping of clearance, srdf, disabled; got {short(raw)}")
        ]
    try:  # the SRDF was found relative to the task file above
        as_collision({**raw, "srdf": None} if isinstance(raw, Mapping) else raw)
    except SettingsError as err:
        return [(here + ((err.field,) if err.field and err.field != "collision" else ()), str(err))]
    return []


def _shape_problem(entry: Any, loc: Loc, folder: Path, kinds: tuple[str, ...]) -> list[tuple[Loc, str]]:
    try:
        Obstacle.from_dict(entry, folder, kinds)
    except (SettingsError, InputError) as err:
        field = getattr(err, "field", None)
        return [(loc + (tuple(field.split(".")) if field else ()), str(err))]
    return []


def _obstacle_problems(task) -> list[tuple[Loc, str]]:
    spec, folder = task.task, task.folder
    problems: list[tuple[Loc, str]] = []
    raw = spec.obstacles
    if raw is not None:
        if not isinstance(raw, list):
            return [(("task", "obstacles"), f"expected a list of shapes ({', '.join(SHAPES)}) with poses, got {raw!r}")]
        for i, entry in enumerate(raw):
            problems += _shape_problem(entry, ("task", "obstacles", i), folder, SHAPES)
    if spec.object is not None and spec.object.shape is not None:
        problems += _shape_problem(spec.object.shape, ("task", "object", "shape"), folder, OBJECT_SHAPES)
    if (raw or (spec.object is not None and spec.object.shape is not None)) and spec.collision is False:
        problems.append(
            (("task", "collision"), "obstacles and an object shape need collision avoidance: remove 'collision: false'")
        )
    return problems


def goal_problems(task: Task) -> list[tuple[Loc, str]]:
    """What is wrong with ``task.orientation`` and ``task.collision`` of a validated task file.

    Args:
        task: the :class:`~coopik.task.Task` (its end-effectors, or its shipped model's, give the count).

    Returns:
        ``(location, message)`` of each problem; empty when both are right.
    """
    from coopik.model.shipped import shipped_model

    spec = task.task
    problems: list[tuple[Loc, str]] = []
    if spec.orientation is not None:
        end_effectors: Sequence[str] | None = task.robot.end_effectors
        if end_effectors is None:  # the load check let it through: a shipped model
            end_effectors = shipped_model(task.robot.model).end_effectors  # type: ignore[union-attr]  # loaded: shipped
        problems += _orientation_problems(spec.orientation, len(end_effectors), spec.object is not None)
    problems += _collision_problems(spec.collision, task.folder)
    problems += _obstacle_problems(task)
    return problems


def orientation_targets(task: Task) -> list[Orientation | None] | None:
    """``task.orientation`` as one :class:`~coopik.goals.Orientation` (or None, free) per end-effector, or None."""
    raw = task.task.orientation
    if raw is None:
        return None
    targets = [None if entry is None else Orientation.from_dict(dict(entry)) for entry in raw]
    return targets if any(t is not None for t in targets) else None


def collision_settings(task: Task) -> CollisionSettings | bool | None:
    """``task.collision`` as :class:`~coopik.goals.CollisionSettings` (its SRDF made absolute), False (off) or None (the default)."""
    raw = task.task.collision
    if raw is None or raw is False:
        return raw
    if isinstance(raw, Mapping):
        values = dict(raw)
        values["disabled"] = tuple(tuple(pair) for pair in values.get("disabled", []))
        if values.get("srdf") is not None:
            values["srdf"] = str((task.folder / Path(values["srdf"]).expanduser()).resolve())
        raw = values
    return as_collision(raw)


def obstacles(task: Task) -> tuple[Obstacle, ...]:
    """``task.obstacles`` as :class:`~coopik.Obstacle` shapes (mesh paths made absolute)."""
    return tuple(Obstacle.from_dict(entry, task.folder) for entry in task.task.obstacles or [])


def object_shape(task: Task) -> Obstacle | None:
    """``task.object.shape`` as an :class:`~coopik.Obstacle` in the object's frame, or None."""
    spec = task.task.object
    if spec is None or spec.shape is None:
        return None
    return Obstacle.from_dict(spec.shape, task.folder, OBJECT_SHAPES)


def robot_problems(task: Task, robot: CooperativeRobot) -> list[tuple[Loc, str]]:
    """What the robot refuses of the task's goals: unknown links in ``disabled``, no collision geometry, ...

    Builds the robot's collision model when ``task.collision`` asks for one (it is kept on the
    robot, so the run that follows does not build it again).
    """
    here: Loc = ("task", "collision")
    settings = collision_settings(task)
    rotations = np.eye(3)[None] if task.task.object is not None else None
    positions = np.zeros((1, 3)) if task.task.object is not None else None
    try:
        resolve_goals(
            robot,
            orientation_targets(task),
            settings,
            1,
            rotations,
            obstacles=obstacles(task),
            object_shape=object_shape(task),
            object_positions=positions,
            algorithm=task.solver.algorithm,
        )
    except FrameNotFound as err:
        pairs = list(settings.disabled) if isinstance(settings, CollisionSettings) else []
        index = next((i for i, pair in enumerate(pairs) if err.name in pair), None)
        return [(here + (("disabled", index) if index is not None else ("disabled",)), str(err))]
    except InputError as err:  # an SRDF file that cannot be parsed
        raw = task.task.collision
        return [(here + (("srdf",) if isinstance(raw, Mapping) and raw.get("srdf") else ()), str(err))]
    except SettingsError as err:
        return [(here if err.field in _COLLISION_FIELDS else ("task", "orientation"), str(err))]
    except CoopikError as err:  # a model without collision geometry
        return [(here, str(err))]
    return []
