"""Reading YAML task (and study) files: one parse with line marks, syntax errors and repeated keys named.

:func:`read_yaml` gives a file's data and its composed nodes (for the lines of later messages);
:func:`load_task` reads a task file and validates it into a :class:`~coopik.task.Task`.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import yaml

from coopik.exceptions import TaskError, TaskProblem
from coopik.task.errors import Loc, dotted, line_of, task_error
from coopik.task.taskfile import Task, validate

__all__ = ["MAX_ALIAS_NODES", "MAX_DEPTH", "read_yaml", "load_task"]

# Values a file may reach through YAML aliases (each alias counts every value it stands for).
# Far above any task's needs; below it sit the files ("billion laughs") whose few lines expand
# to billions of values, which validation and messages would then walk for minutes.
MAX_ALIAS_NODES = 100_000
MAX_DEPTH = 100  # lists and mappings inside each other: a task needs 4 levels, and Python's stack ends near 300


def _duplicate_key(node: yaml.Node | None, loc: Loc = (), seen: set[int] | None = None) -> tuple[Loc, int] | None:
    """The location and line of the first key repeated in a mapping under ``node``, if any."""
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
                    return loc + (k.value,), k.start_mark.line + 1
                keys.add(k.value)
            found = _duplicate_key(v, loc + ((k.value,) if isinstance(k, yaml.ScalarNode) else ()), seen)
            if found:
                return found
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            found = _duplicate_key(item, loc + (i,), seen)
            if found:
                return found
    return None


def _size_problem(root: yaml.Node | None) -> tuple[Loc, str] | None:
    """Where and why the nodes under ``root`` are too large to walk, or None.

    Too large: nested deeper than :data:`MAX_DEPTH`, or standing for more than
    :data:`MAX_ALIAS_NODES` values through aliases.
    """
    sizes: dict[int, int] = {}  # id(node) -> values it stands for, aliases expanded

    def size(node: yaml.Node) -> int:  # recursion as deep as the node's subtree: MAX_DEPTH at most
        if id(node) not in sizes:
            sizes[id(node)] = 0  # a recursive alias counts once, not forever
            children = node.value if isinstance(node, yaml.SequenceNode) else []
            if isinstance(node, yaml.MappingNode):
                children = [n for pair in node.value for n in pair]
            sizes[id(node)] = 1 + sum(size(child) for child in children)
        return sizes[id(node)]

    # Each node is entered once, in the file's order; a node met again is an alias and adds all it stands for.
    seen: set[int] = set()
    through_aliases = 0
    stack: list[tuple[yaml.Node, Loc]] = [(root, ())] if root is not None else []
    while stack:
        node, loc = stack.pop()
        if id(node) in seen:
            through_aliases += size(node)
            if through_aliases > MAX_ALIAS_NODES:
                return loc, (
                    f"YAML aliases here expand to more than {MAX_ALIAS_NODES} values "
                    "(coopik.task.loader.MAX_ALIAS_NODES); write the values out, or raise that cap"
                )
            continue
        seen.add(id(node))
        if len(loc) > MAX_DEPTH:
            return loc[:4], f"values nested more than {MAX_DEPTH} levels deep (coopik.task.loader.MAX_DEPTH)"
        if isinstance(node, yaml.SequenceNode):
            stack.extend((child, loc + (i,)) for i, child in reversed(list(enumerate(node.value))))
        elif isinstance(node, yaml.MappingNode):
            for k, v in reversed(node.value):
                stack.append((v, loc + (k.value if isinstance(k, yaml.ScalarNode) else "<key>",)))
    return None


_FLOW_DEPTH = 2 * MAX_DEPTH  # brackets open at once ("[[[...", "{{...") where the scanner stops


class _TooDeep(Exception):
    """The scanner stopped at :data:`_FLOW_DEPTH` open brackets; ``mark`` says where."""

    def __init__(self, mark: yaml.Mark):
        super().__init__(str(mark))
        self.mark = mark


class _TaskLoader(yaml.SafeLoader):
    """SafeLoader that also reads YAML 1.2 floats such as ``1e-4`` (YAML 1.1 wants ``1.0e-4``).

    It stops at brackets nested :data:`_FLOW_DEPTH` deep: PyYAML's scanner keeps a possible key
    per open bracket and looks at all of them at every token, so 3000 nested brackets took it
    1.8 s to reach the composer's recursion limit. Shallower values past :data:`MAX_DEPTH` are
    composed and refused with their field (:func:`_size_problem`).
    """

    def fetch_flow_collection_start(self, TokenClass: Any) -> None:
        if self.flow_level >= _FLOW_DEPTH:
            raise _TooDeep(self.get_mark())
        super().fetch_flow_collection_start(TokenClass)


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
        TaskError: the file is missing or unreadable, not YAML (with the line and column),
            nests values deeper than :data:`MAX_DEPTH`, holds aliases that expand to more than
            :data:`MAX_ALIAS_NODES` values, or repeats a key in a mapping (with the key's field
            and line in ``problems``).
    """
    display = str(path)
    if not path.is_file():
        raise TaskError(
            f"{display}: {kind} file not found" + (" (it is a folder)" if path.is_dir() else ""), file=display
        )
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as err:
        raise TaskError(f"{display}: cannot read the {kind} file: {err}", file=display) from None
    # One parse gives both the nodes (with line marks, for messages) and the data.
    loader = _TaskLoader(text)
    try:
        root = loader.get_single_node()
        # before construction: the values themselves stay shared, but what walks them later does not
        problem = _size_problem(root)
        if problem is not None:
            loc, message = problem
            raise task_error(display, [(loc, line_of(root, loc), message)])
        data = loader.construct_document(root) if root is not None else None
    except _TooDeep as err:
        raise TaskError(
            f"{display}, line {err.mark.line + 1}: values nested more than {MAX_DEPTH} levels deep "
            "(coopik.task.loader.MAX_DEPTH)",
            file=display,
        ) from None
    except RecursionError:  # PyYAML composes nested nodes recursively: a few hundred levels end it
        raise TaskError(
            f"{display}: values nested more than {MAX_DEPTH} levels deep (coopik.task.loader.MAX_DEPTH)", file=display
        ) from None
    except yaml.MarkedYAMLError as err:
        mark = err.problem_mark or err.context_mark
        line = f", line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = "; ".join(str(p) for p in (err.context, err.problem) if p)
        raise TaskError(f"{display}{line}: YAML syntax error: {problem}", file=display) from None
    except yaml.YAMLError as err:
        raise TaskError(f"{display}: YAML syntax error: {err}", file=display) from None
    finally:
        loader.dispose()
    duplicate = _duplicate_key(root)
    if duplicate:
        loc, line = duplicate
        message = f"key {loc[-1]!r} appears twice in the same mapping"
        # The message names the key, not its field: the line says where it is.
        raise TaskError(
            f"{display}, line {line}: {message}", file=display, problems=[TaskProblem(dotted(loc), line, message)]
        )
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
            f"{path}: the task file is empty; expected a mapping with the keys {', '.join(Task.model_fields)}",
            file=str(path),
        )
    return validate(data, path, root, display=str(path))
