"""Nothing lost, nothing silently wrong: one run per results folder, a changed model is not
mixed into a resumed run, no run file is overwritten without asking, contradictory flags are
refused, and settings and optimizer reports do not pass off a wrong value as a right one."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import coopik
import coopik.run.tracker
from coopik import paper
from coopik.exceptions import InputError, ResultsError, SettingsError
from coopik.optimizers import SDESettings, minimize
from coopik.problem.paper_objective import ProblemSettings
from coopik.run.result_files import METRICS, SUMMARY, TRAJECTORY

TESTS = Path(__file__).resolve().parents[1]
SEED = 5


def track(*args, **kwargs):
    """``track_path`` with the paper's ``sde`` (one point per chunk) and no progress bar."""
    kwargs.setdefault("algorithm", "sde")
    kwargs.setdefault("progress", False)
    return coopik.track_path(*args, **kwargs)


@pytest.fixture(scope="module")
def circle3():
    return coopik.paths.circular(200)[:3]


def _interrupt_at(k_stop):
    def on_point(k, sol):
        if k == k_stop:
            raise KeyboardInterrupt

    return on_point


def _k_column(path: Path) -> list[str]:
    lines = [line for line in path.read_text().splitlines() if line]
    return [line.split(",", 1)[0] for line in lines[1:]]


# ---- one run per folder -------------------------------------------------------------------------

# Solves point 0 into sys.argv[1], says so in sys.argv[2], then waits for sys.argv[3] (which the
# test never writes: it kills this process, as a crash would).
HOLDER = """
import sys, time
from pathlib import Path
sys.path.insert(0, sys.argv[4])
import coopik
from coopik import paper

out, ready, release = (Path(a) for a in sys.argv[1:4])

def on_point(k, sol):
    if k == 0:
        ready.write_text("point 0 saved")
        while not release.exists():
            time.sleep(0.01)

coopik.track_path(coopik.CooperativeRobot.youbots(), coopik.paths.circular(200)[:3], paper.RELATIVE, paper.PART1_X0,
                  algorithm="sde", rng=5, progress=False, out=out, on_point=on_point)
"""


def test_a_second_run_into_a_folder_being_written_is_refused_naming_the_pid_and_a_crash_frees_it(
    youbot_pair, circle3, tmp_path
):
    out, ready, release = tmp_path / "run", tmp_path / "ready", tmp_path / "release"
    holder = subprocess.Popen(
        [sys.executable, "-c", HOLDER, out, ready, release, TESTS],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        deadline = time.monotonic() + 120
        while not ready.exists():
            assert holder.poll() is None, holder.stderr.read()
            assert time.monotonic() < deadline, "the holder process never saved point 0"
            time.sleep(0.02)
        for flags in ({"overwrite": True}, {"resume": True}):
            with pytest.raises(ResultsError, match=rf"being written by another run \(pid {holder.pid}\)"):
                track(youbot_pair, circle3, paper.RELATIVE, paper.PART1_X0, rng=SEED, out=out, **flags)
        assert _k_column(out / TRAJECTORY) == ["0"]  # the refused runs wrote nothing
    finally:
        holder.kill()  # no clean-up runs: the operating system releases the lock
        holder.wait(timeout=30)
    resumed = track(youbot_pair, circle3, paper.RELATIVE, paper.PART1_X0, rng=SEED, out=out, resume=True)
    assert resumed.completed == 3 and resumed.dropped == 0
    for name in (TRAJECTORY, METRICS):
        assert _k_column(out / name) == ["0", "1", "2"], name
    reference = track(youbot_pair, circle3, paper.RELATIVE, paper.PART1_X0, rng=SEED)
    np.testing.assert_array_equal(coopik.TrackingResult.load(out).x, reference.x)


def test_a_run_in_this_process_refuses_a_folder_it_is_writing_itself(youbot_pair, circle3, tmp_path):
    out = tmp_path / "run"

    def nested(k, sol):
        if k == 0:
            track(youbot_pair, circle3, paper.RELATIVE, paper.PART1_X0, rng=SEED, out=out, overwrite=True)

    with pytest.raises(ResultsError, match=rf"being written by another run \(pid {os.getpid()}\)"):
        track(youbot_pair, circle3, paper.RELATIVE, paper.PART1_X0, rng=SEED, out=out, on_point=nested)
    # the failed run released the folder: it can be resumed at once
    assert track(youbot_pair, circle3, paper.RELATIVE, paper.PART1_X0, rng=SEED, out=out, resume=True).completed == 3


# ---- summaries are made durable once per checkpoint, not per point --------------------------------


def test_both_csv_files_and_the_summary_are_fsynced_at_checkpoints_only(youbot_pair, monkeypatch, tmp_path):
    synced = []
    real_fsync = os.fsync

    def fsync(fd):
        synced.append(os.fstat(fd).st_ino)
        real_fsync(fd)

    monkeypatch.setattr(os, "fsync", fsync)
    monkeypatch.setattr(coopik.run.tracker, "CHECKPOINT_INTERVAL", 1e9)  # checkpoints: at the start and the end
    out = tmp_path / "run"
    path = coopik.paths.circular(200)[:8]
    track(youbot_pair, path, paper.RELATIVE, paper.PART1_X0, rng=SEED, out=out)
    for name in (TRAJECTORY, METRICS, SUMMARY):
        assert (out / name).stat().st_ino in synced, name
    assert len(synced) <= 8  # two checkpoints (3 files and the folder each), whatever the number of points


# ---- a changed model is not mixed in ------------------------------------------------------------


def test_resume_with_a_changed_urdf_at_the_same_path_is_refused_and_the_summary_records_the_model_hash(
    youbot_pair, circle3, tmp_path
):
    urdf = tmp_path / "pair.urdf"
    urdf.write_text(youbot_pair.source.xml)
    robot = coopik.CooperativeRobot.from_file(urdf, youbot_pair.end_effectors)
    out = tmp_path / "run"
    with pytest.raises(KeyboardInterrupt):
        track(robot, circle3, paper.RELATIVE, paper.PART1_X0, rng=SEED, out=out, on_point=_interrupt_at(0))
    saved_hash = json.loads((out / SUMMARY).read_text())["model_hash"]
    assert saved_hash and all(isinstance(v, str) and v for v in saved_hash.values())

    mount = 'xyz="0.1662 0.0 0.0989"'
    assert mount in urdf.read_text()
    urdf.write_text(urdf.read_text().replace(mount, 'xyz="0.1700 0.0 0.0989"', 1))  # mm1's arm moves 3.8 mm
    changed = coopik.CooperativeRobot.from_file(urdf, youbot_pair.end_effectors)
    assert changed.spec == robot.spec  # the same file name: only the model's text tells them apart
    with pytest.raises(ResultsError, match="the robot model changed since the run was saved") as err:
        track(changed, circle3, paper.RELATIVE, paper.PART1_X0, rng=SEED, out=out, resume=True)
    assert "URDF" in str(err.value)
    assert coopik.TrackingResult.load(out).completed == 1  # the folder is left as it was

    # comments (xacro writes the source path into one) and layout are not the model
    declaration, rest = youbot_pair.source.xml.split("\n", 1)
    urdf.write_text(declaration + "\n<!-- moved to another checkout -->\n" + rest.replace("\n  ", "\n    "))
    same = coopik.CooperativeRobot.from_file(urdf, youbot_pair.end_effectors)
    assert track(same, circle3, paper.RELATIVE, paper.PART1_X0, rng=SEED, out=out, resume=True).completed == 3


# ---- nothing overwritten without asking ------------------------------------------------------------


@pytest.mark.parametrize("flags", [{}, {"resume": True}])
@pytest.mark.parametrize("present", [(TRAJECTORY,), (METRICS,), (TRAJECTORY, METRICS)])
def test_a_folder_with_run_files_but_no_summary_is_not_overwritten_without_overwrite(
    youbot_pair, circle3, tmp_path, present, flags
):
    out = tmp_path / "run"
    out.mkdir()
    for name in present:
        (out / name).write_text("k,some,earlier,run\n0,1.0,2.0,3.0\n")
    with pytest.raises(ResultsError, match=present[0]) as err:
        track(youbot_pair, circle3, paper.RELATIVE, paper.PART1_X0, rng=SEED, out=out, **flags)
    assert "overwrite" in str(err.value)
    for name in present:
        assert (out / name).read_text() == "k,some,earlier,run\n0,1.0,2.0,3.0\n", name
    assert not (out / SUMMARY).exists()
    track(youbot_pair, circle3[:1], paper.RELATIVE, paper.PART1_X0, rng=SEED, out=out, overwrite=True)
    assert _k_column(out / TRAJECTORY) == ["0"]


def test_resume_and_overwrite_together_raise_input_error_before_touching_the_folder(youbot_pair, circle3, tmp_path):
    out = tmp_path / "run"
    with pytest.raises(InputError, match="resume") as err:
        track(youbot_pair, circle3, paper.RELATIVE, paper.PART1_X0, rng=SEED, out=out, resume=True, overwrite=True)
    assert "overwrite" in str(err.value)
    assert not out.exists()


# ---- booleans are not numbers, NaN is not a budget --------------------------------------------------


@pytest.mark.parametrize("value", [True, False])
@pytest.mark.parametrize("name", ["alpha", "beta", "delta", "tolerance"])
def test_a_boolean_objective_weight_or_tolerance_raises_settings_error_naming_the_field(name, value):
    with pytest.raises(SettingsError, match=rf"'{name}'.*(true|false)") as err:
        ProblemSettings.from_dict({name: value})
    assert "bool" in str(err.value)
    with pytest.raises(SettingsError, match=rf"'{name}'"):
        ProblemSettings(**{name: value})


def test_numpy_numbers_are_still_accepted_as_objective_settings():
    s = ProblemSettings(alpha=np.float64(2.0), beta=1, tolerance=np.float64(1e-5))
    assert s.alpha == 2.0 and s.beta == 1 and s.tolerance == 1e-5


def test_an_objective_that_returns_only_nan_is_reported_as_such_not_as_a_used_budget():
    bounds = (-np.ones(4), np.ones(4))
    result = minimize(
        lambda X: np.full(X.shape[0], np.nan),
        bounds,
        algorithm="sde",
        settings=SDESettings(population=10, max_generations=5),
        rng=0,
    )
    assert not result.found
    assert "NaN for every point" in result.message
    assert "budget" not in result.message
    assert str(result.evaluations) in result.message


def test_an_objective_that_is_nan_on_part_of_the_box_reports_its_usual_message():
    def half_nan(X):
        f = (X**2).sum(axis=1)
        return np.where(X[:, 0] > 0, np.nan, f)

    result = minimize(
        half_nan,
        (-np.ones(3), np.ones(3)),
        algorithm="sde",
        settings=SDESettings(population=10, max_generations=5),
        rng=0,
    )
    assert result.message == "generation budget used" and np.isfinite(result.fun) and result.x[0] <= 0
