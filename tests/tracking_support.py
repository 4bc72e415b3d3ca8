"""Runs and helpers shared by the tracking and results tests (test_tracking, test_results, ...)."""

from __future__ import annotations

import csv
import json
import shutil
from pathlib import Path

import numpy as np

import coopik
from coopik import paper
from coopik.run.result_files import SUMMARY

M = 10
SEED = 5
ARRAYS = ("x", "errors", "positions", "motion", "max_step", "generations", "evaluations", "found", "in_bounds")
SIX = 6


def track(*args, **kwargs):
    """``track_path`` with the paper's ``sde``, solved one point at a time (the per-point semantics
    of saving, interrupting and resuming; the batched solvers are tested elsewhere)."""
    kwargs.setdefault("algorithm", "sde")
    return coopik.track_path(*args, **kwargs)


def circle(m: int = M) -> np.ndarray:
    """The first ``m`` points of the paper's circle [m]."""
    return coopik.paths.circular(200)[:m]


def solved_run(robot, tmp_path_factory, m: int):
    """``(result, folder)`` of an uninterrupted run of the first ``m`` circle points, written as it goes."""
    out = tmp_path_factory.mktemp(f"run{m}")
    result = track(robot, circle(m), paper.RELATIVE, paper.PART1_X0, rng=SEED, progress=False, out=out)
    return result, out


def assert_same_run(a, b, *, time_too=False):
    for name in ARRAYS + (("time",) if time_too else ()):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


def set_completed(folder: Path, k: int) -> None:
    """Make ``summary.json`` count ``k`` points."""
    summary = json.loads((folder / SUMMARY).read_text())
    summary["completed"] = k
    (folder / SUMMARY).write_text(json.dumps(summary))


def keep_rows(path: Path, k: int) -> None:
    """Keep the header and the first ``k`` rows of a CSV file."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    with open(path, "w", newline="") as f:
        csv.writer(f).writerows(rows[: 1 + k])


def copy_run(folder: Path, tmp_path: Path, name: str = "copy") -> Path:
    """A copy of a results folder."""
    out = tmp_path / name
    shutil.copytree(folder, out)
    return out


def truncate_last_line(path: Path, chars: int) -> None:
    """Cut ``chars`` characters off the end of a file's last line (a lost write)."""
    text = path.read_text().rstrip("\n")
    path.write_text(text[:-chars])


def hand_built(k: int = 3, end_effectors: tuple[str, ...] = ("a", "b"), joints: tuple[str, ...] = ("j1", "j2")):
    """A :class:`~coopik.TrackingResult` of ``k`` made-up points (no robot, no solving)."""
    n, d = len(end_effectors), len(joints)
    rng = np.random.default_rng(k)
    return coopik.TrackingResult(
        path=rng.random((k + 1, 3)),
        relative=rng.random((n - 1, 3)),
        x0=rng.random(d),
        x=rng.random((k, d)),
        errors=rng.random((k, n)) * 1e-5,
        positions=rng.random((k, n, 3)),
        motion=rng.random(k),
        max_step=rng.random(k),
        time=rng.random(k),
        generations=np.arange(k),
        evaluations=np.arange(k) * 10,
        found=np.arange(k) % 2 == 0,
        in_bounds=np.ones(k, dtype=bool),
        phase=np.array(["local"] * k, dtype="<U7"),
        joint_names=list(joints),
        end_effectors=list(end_effectors),
        algorithm="lm",
        seed=3,
        settings={},
        objective={"tolerance": 1e-4},
    )
