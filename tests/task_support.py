"""Helpers of the task-file tests: a base task file, writing a variant, the error it raises."""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest

from coopik.exceptions import TaskError
from coopik.task import load_task

BASE = """\
robot:
  model: youbots
task:
  relative: [[0.0, -0.5, 0.0]]
  initial: neutral
  path:
    type: circular
    points: 200
"""


def write(tmp_path: Path, text: str, name: str = "task.yaml") -> Path:
    file = tmp_path / name
    file.write_text(textwrap.dedent(text))
    return file


def task_error(file: Path) -> str:
    with pytest.raises(TaskError) as info:
        load_task(file)
    return str(info.value)


def alias_bomb(levels: int = 9) -> str:
    """A 10-line task file ("billion laughs") whose ``task.relative`` expands to 9**levels numbers through aliases."""
    names = "abcdefghijklmnopqrstuvwxyz"[:levels]
    anchors = [f"  - &{names[0]} [1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    anchors += [f"  - &{n} [{', '.join([f'*{p}'] * 9)}]" for p, n in zip(names, names[1:])]
    return "robot:\n  model: youbots\nlaughs:\n" + "\n".join(anchors) + f"\ntask:\n  relative: *{names[-1]}\n"
