"""Task-file errors: each problem as a dotted field, its YAML line and a message, gathered in a TaskError.

:func:`task_error` builds the :class:`~coopik.exceptions.TaskError` (its message and its
``problems``) from ``(location, line, message)`` triples; :func:`line_of` finds a location's
line in the composed YAML; :func:`describe` turns a pydantic error into a location and a
message that says what was expected, with the keys allowed where a key is unknown;
:func:`validated` checks a parsed file against its schema and raises the error of every problem
(task files and study files alike).
"""

from __future__ import annotations

import reprlib
from collections.abc import Callable, Iterable, Mapping
from typing import Any, TypeVar

import yaml
from pydantic import BaseModel, ValidationError

from coopik import paths
from coopik.exceptions import TaskError, TaskProblem

__all__ = ["Loc", "dotted", "line_of", "task_error", "keys_at", "describe", "validated", "short"]

Loc = tuple[str | int, ...]  # a location in the file: keys and list indices, outermost first
Model = TypeVar("Model", bound=BaseModel)


def dotted(loc: Loc) -> str:
    """``loc`` as the user writes it: ``task.path.points``, ``task.relative[0][2]``."""
    out = ""
    for elem in loc:
        if isinstance(elem, int):
            out += f"[{elem}]"
        else:
            out += ("." if out else "") + str(elem)
    return out or "<top level>"


def line_of(root: yaml.Node | None, loc: Loc) -> int | None:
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


def task_error(display: str, problems: Iterable[tuple[Loc, int | None, str]]) -> TaskError:
    """The :class:`TaskError` of ``problems`` in the file ``display``.

    One problem reads ``file, line N: field: message``; several are listed one a line under
    ``file: K problems:``. The error keeps the file and each problem as a
    :class:`~coopik.exceptions.TaskProblem` (dotted field, line, message).

    Args:
        display: the file as the user named it.
        problems: ``(location, line or None, message)`` of each problem, in the file's order.
    """
    found = [TaskProblem(dotted(loc), line, message) for loc, line, message in problems]
    if len(found) == 1:
        field, line, message = found[0]
        text = f"{display}" + (f", line {line}" if line is not None else "") + f": {field}: {message}"
    else:
        text = f"{display}: {len(found)} problems:\n" + "\n".join(
            "  " + (f"line {line}: " if line is not None else "") + f"{field}: {message}"
            for field, line, message in found
        )
    return TaskError(text, file=display, problems=found)


def keys_at(raw_loc: Loc, root: type[BaseModel]) -> list[str] | None:
    """The keys the schema ``root`` allows at ``raw_loc`` (a pydantic location, union tags included)."""
    cls: Any = root
    i = 0
    while i < len(raw_loc):
        elem = raw_loc[i]
        if not (isinstance(cls, type) and issubclass(cls, BaseModel)) or elem not in cls.model_fields:
            return None
        if i == 1 and raw_loc[:2] == ("task", "path"):
            # the discriminated union of path specs: the next element is the type's tag
            if i + 1 >= len(raw_loc) or raw_loc[i + 1] not in paths.path_types():
                return None
            cls = paths.path_type(str(raw_loc[i + 1])).spec
            i += 2
            continue
        cls = cls.model_fields[elem].annotation
        i += 1
    if isinstance(cls, type) and issubclass(cls, BaseModel):
        return list(cls.model_fields)
    return None


# Bounded in depth and width as well as in length: a value built of YAML aliases can stand for
# billions of items while taking a few objects, and a plain repr() would write them all out.
_REPR = reprlib.Repr()
_REPR.maxlevel, _REPR.maxlist, _REPR.maxtuple, _REPR.maxdict, _REPR.maxset = 3, 4, 4, 4, 4
_REPR.maxstring = _REPR.maxother = _REPR.maxlong = 40


def short(value: Any) -> str:
    """``value`` as a message quotes it: at most 60 characters, never expanding more than a few items."""
    text = _REPR.repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def describe(error: Mapping[str, Any], root: type[BaseModel]) -> tuple[Loc, str]:
    """A pydantic error of validating ``root`` as (location in the file, message saying what was expected)."""
    raw: Loc = tuple(error["loc"])
    loc = raw
    # A discriminated union puts the tag in the location (task.path.<type>.points); the file has no such key.
    if len(raw) >= 3 and raw[:2] == ("task", "path") and raw[2] in paths.path_types():
        loc = raw[:2] + raw[3:]
    kind = error["type"]
    valid = ", ".join(paths.path_types())
    if kind == "union_tag_invalid":
        return loc + ("type",), f"unknown path type {error['ctx']['tag']!r}; expected one of: {valid}"
    if kind == "union_tag_not_found":
        return loc + ("type",), f"required key 'type' is missing; expected one of: {valid}"
    if kind == "extra_forbidden":
        allowed = keys_at(raw[:-1], root)
        hint = f"; allowed keys here: {', '.join(allowed)}" if allowed else ""
        return loc, f"unknown key {loc[-1]!r}{hint}"
    if kind == "missing":
        return loc, f"required key {loc[-1]!r} is missing"
    if kind == "less_than_equal" and loc[-1:] == ("points",):
        return (
            loc,
            f"must be at most {paths.MAX_POINTS} points (coopik.paths.MAX_POINTS), got {short(error.get('input'))}",
        )
    if kind in ("too_short", "too_long"):
        ctx = error.get("ctx", {})
        bound = "at least" if kind == "too_short" else "at most"
        limit = ctx.get("min_length" if kind == "too_short" else "max_length")
        return loc, f"expected {bound} {limit} items, got {ctx.get('actual_length')}: {short(error.get('input'))}"
    if kind == "value_error":  # a validator of the schema's own: its message says what was expected
        return loc, f"{error['ctx']['error']}, got {short(error.get('input'))}"
    if kind in ("model_type", "model_attributes_type", "dict_type"):
        return loc, f"expected a mapping (key: value), got {short(error.get('input'))}"
    return loc, f"{error['msg']}, got {short(error.get('input'))}"


def validated(
    schema: type[Model],
    data: Any,
    display: str,
    nodes: yaml.Node | None,
    describe_error: Callable[[Mapping[str, Any], type[BaseModel]], tuple[Loc, str]] = describe,
    origin: str | None = None,
) -> Model:
    """``data`` (a parsed file) validated by the pydantic ``schema`` of its top level.

    Args:
        schema: the model of the whole file.
        data: the file's content.
        display: the file as the user named it, for messages.
        nodes: the composed YAML, for the lines of messages (None: no lines).
        describe_error: a pydantic error as (location, message); default :func:`describe`.
        origin: where the values came from when not the file (e.g. "command-line override"),
            added to each message.

    Raises:
        TaskError: the content is not a mapping, or does not match the schema (every problem,
            each with its field and line).
    """
    if not isinstance(data, Mapping):
        kind = "nothing" if data is None else type(data).__name__
        raise TaskError(
            f"{display}: the top level must be a mapping with the keys {', '.join(schema.model_fields)}, got {kind}",
            file=display,
        )
    try:
        return schema.model_validate(data)
    except ValidationError as exc:
        problems = []
        for error in exc.errors(include_url=False):
            loc, message = describe_error(error, schema)
            if origin:
                message += f" (from the {origin})"
            problems.append((loc, line_of(nodes, loc), message))
        raise task_error(display, problems) from None
