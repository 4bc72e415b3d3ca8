"""Tests of a run's orientation errors and clearance in its folder, summary, resume checks and plots."""

from __future__ import annotations

import copy
import csv
import json

import numpy as np
import pytest
from tracking_support import copy_run, hand_built, set_completed, truncate_last_line

import coopik
from coopik import paper
from coopik.exceptions import ResultsError
from coopik.goals import Orientation
from coopik.report import tracking_figures
from coopik.report.canvas import FLOOR_LABEL
from coopik.run.checkpoint import open_output, summary_text
from coopik.run.result_files import CHECKSUMS, METRICS, SUMMARY, metric_columns, read_run

CLEARANCE = 0.02  # [m] the asked clearance of the made-up runs


def with_goals(k: int = 4, orientation: bool = True, collision: bool = True) -> coopik.TrackingResult:
    """A made-up run of ``k`` points whose first end-effector has an orientation target, the second none."""
    result = hand_built(k)
    rng = np.random.default_rng(10 + k)
    m = result.n_points
    result.goals = {
        "orientation": [{"frame": "world", "weight": 1.0, "axis": "z", "direction": [0.0, 0.0, -1.0]}, None]
        if orientation
        else None,
        "collision": {"clearance": CLEARANCE, "srdf": None, "disabled": []} if collision else None,
        "frames": [0] if orientation else [],
        "axes": [[0.0, 0.0, 1.0]] if orientation else [],
        "directions": np.tile([0.0, 0.0, -1.0], (m, 1 if orientation else 0, 1)).tolist(),
    }
    if orientation:
        result.orientation_errors = np.stack([rng.random(k) * 1e-3, np.full(k, np.nan)], axis=1)
    if collision:
        result.clearance = np.linspace(-0.005, 0.05, k)
    return result


def assert_same_goals(a, b) -> None:
    for name in ("orientation_errors", "clearance"):
        old, new = getattr(a, name), getattr(b, name)
        assert (old is None) == (new is None), name
        if old is not None:
            np.testing.assert_array_equal(old, new, err_msg=name)
    assert a.goals == b.goals


def header(folder) -> list[str]:
    with open(folder / METRICS, newline="") as f:
        return next(csv.reader(f))


@pytest.mark.parametrize("orientation, collision", [(True, True), (True, False), (False, True)])
def test_a_run_with_goals_round_trips_its_errors_clearance_and_goals(tmp_path, orientation, collision):
    result = with_goals(5, orientation, collision)
    loaded = coopik.TrackingResult.load(result.save(tmp_path / "run"))
    assert loaded.dropped == 0
    assert_same_goals(result, loaded)
    np.testing.assert_array_equal(loaded.x, result.x)
    np.testing.assert_array_equal(loaded.motion, result.motion)
    np.testing.assert_array_equal(loaded.in_bounds, result.in_bounds)


def test_the_goal_columns_are_there_only_when_the_run_has_the_goals(tmp_path):
    ees = ["a", "b"]
    plain = hand_built(3).save(tmp_path / "plain")
    assert header(plain) == metric_columns(ees) + list(CHECKSUMS)
    assert not any(c.startswith("orientation_error") or c == "clearance" for c in header(plain))
    assert json.loads((plain / SUMMARY).read_text())["goals"] is None
    assert "clearance_min" not in json.loads((plain / SUMMARY).read_text())
    both = with_goals(3).save(tmp_path / "both")
    columns = header(both)
    assert columns == metric_columns(ees, orientation=True, clearance=True) + list(CHECKSUMS)
    assert columns[12:15] == ["orientation_error_a", "orientation_error_b", "clearance"]
    rows = list(csv.reader(open(both / METRICS, newline="")))[1:]
    assert all(row[13] == "nan" for row in rows)  # the free end-effector
    only = with_goals(3, orientation=False).save(tmp_path / "clearance")
    assert header(only) == metric_columns(ees, clearance=True) + list(CHECKSUMS)


def test_a_run_without_goals_writes_the_rows_it_wrote_before_goals_existed():
    from coopik.run.result_files import rows_text

    result = hand_built(3)
    _, metrics = rows_text(result, 0, 3)
    fields = [row.split(",") for row in metrics.splitlines()]
    assert all(len(f) == len(metric_columns(result.end_effectors)) + len(CHECKSUMS) for f in fields)
    assert [float(f[12]) for f in fields] == result.motion.tolist()  # motion right after the positions


def test_an_empty_run_with_goals_has_their_columns_from_its_first_checkpoint(tmp_path):
    result = with_goals(0)
    assert result.orientation_errors.shape == (0, 2) and result.clearance.shape == (0,)
    folder = result.save(tmp_path / "run")
    assert "clearance" in header(folder)
    loaded = coopik.TrackingResult.load(folder)
    assert loaded.orientation_errors.shape == (0, 2) and loaded.clearance.shape == (0,)


def test_the_summary_figures_of_the_goals_are_numpys():
    result = with_goals(6)
    summary = result.summary()
    errors = result.orientation_errors
    assert summary["goals"] == result.goals
    assert summary["orientation_rms"]["a"] == pytest.approx(np.sqrt(np.mean(errors[:, 0] ** 2)), rel=1e-15)
    assert summary["orientation_max"]["a"] == np.max(errors[:, 0])
    assert summary["orientation_rms"]["b"] is None and summary["orientation_max"]["b"] is None  # free
    assert summary["clearance_min"] == np.min(result.clearance)
    assert summary["points_too_close"] == np.flatnonzero(result.clearance < CLEARANCE).tolist() == [0, 1, 2]
    keys = list(summary)
    assert keys.index("orientation_rms") == keys.index("points_outside_bounds") + 1
    json.dumps(summary)


def test_summary_text_writes_the_goals_and_the_points_too_close_on_one_line_each():
    result = with_goals(6)
    text = summary_text(result.summary())
    assert json.loads(text)["goals"] == result.goals
    for key in ("goals", "points_too_close"):
        assert sum(line.lstrip().startswith(f'"{key}"') for line in text.splitlines()) == 1
    assert len(text.splitlines()) < 90
    fixed: dict[str, str] = {}
    first = summary_text(result.summary(), fixed)
    assert "goals" in fixed and summary_text(result.summary(inputs=False), fixed) == first  # written once, reused


def test_keep_first_and_a_torn_row_keep_the_goal_arrays_as_long_as_the_points(tmp_path):
    result = with_goals(5)
    folder = result.save(tmp_path / "run")
    out = copy_run(folder, tmp_path)
    truncate_last_line(out / METRICS, 3)
    with pytest.warns(UserWarning, match=f"{METRICS} line 6"):
        loaded = coopik.TrackingResult.load(out)
    assert loaded.completed == 4
    assert loaded.orientation_errors.shape == (4, 2) and loaded.clearance.shape == (4,)
    np.testing.assert_array_equal(loaded.clearance, result.clearance[:4])
    result.keep_first(2)
    assert result.orientation_errors.shape == (2, 2) and result.clearance.shape == (2,)


def test_a_changed_goal_value_in_metrics_csv_is_caught_by_its_checksum(tmp_path):
    folder = with_goals(4).save(tmp_path / "run")
    lines = (folder / METRICS).read_text().splitlines(keepends=True)
    fields = lines[3].split(",")
    fields[14] = repr(float(fields[14]) + 1.0)  # point 2's clearance
    lines[3] = ",".join(fields)
    (folder / METRICS).write_text("".join(lines))
    assert read_run(folder)["clearance"].shape == (2,)


def _resumable(saved: coopik.TrackingResult) -> coopik.TrackingResult:
    fresh = copy.deepcopy(saved)
    fresh.keep_first(0)
    return fresh


@pytest.mark.parametrize(
    "change, named",
    [
        (lambda g: g["orientation"][0].update(direction=[0.0, 1.0, 0.0]), "orientation targets"),
        (lambda g: g.update(orientation=None), "orientation targets"),
        (lambda g: g["collision"].update(clearance=0.05), "collision settings"),
        (lambda g: g.update(collision=None), "collision settings"),
        (lambda g: g["directions"][1][0].__setitem__(0, 1.0), "world directions"),
    ],
)
def test_resuming_with_other_goals_is_refused_naming_what_differs(tmp_path, change, named):
    saved = with_goals(2)
    saved.model_hash = {"urdf": "u", "end_effectors": "e", "bounds": "b"}
    saved.save(tmp_path / "run")
    fresh = _resumable(saved)
    change(fresh.goals)
    with pytest.raises(ResultsError, match=named) as err:
        open_output(tmp_path / "run", fresh, resume=True, overwrite=False)
    assert err.value.folder == str(tmp_path / "run")
    writer, result = open_output(tmp_path / "run", _resumable(saved), resume=True, overwrite=False)
    writer.close()
    assert result.completed == 2
    assert_same_goals(saved, result)


def test_a_run_saved_without_goals_is_not_resumed_with_goals(tmp_path):
    saved = hand_built(2)
    saved.model_hash = {"urdf": "u", "end_effectors": "e", "bounds": "b"}
    saved.save(tmp_path / "run")
    fresh = _resumable(saved)
    fresh.goals = {"orientation": None, "collision": {"clearance": 0.02, "srdf": None, "disabled": []}}
    with pytest.raises(ResultsError, match="collision settings None"):
        open_output(tmp_path / "run", fresh, resume=True, overwrite=False)


def test_the_errors_plot_has_an_orientation_and_a_clearance_panel_when_the_run_has_them(tmp_path):
    labels = lambda fig: [ax.get_ylabel() for ax in fig.axes]  # noqa: E731
    plain = tracking_figures(hand_built(5))["tracking_errors.png"]
    assert labels(plain) == [
        "position error [m]",
        "joint motion\n[m and rad, one norm]",  # hand_built's joints have no known unit
        "time per point [ms]",
    ]
    result = with_goals(5)
    fig = tracking_figures(result)["tracking_errors.png"]
    assert labels(fig)[:3] == ["position error [m]", "orientation error [rad]", "clearance [m]"]
    orientation, clearance = fig.axes[1], fig.axes[2]
    drawn = [
        line.get_label()
        for line in orientation.get_lines()
        if len(line.get_xdata()) and line.get_label() != FLOOR_LABEL
    ]
    assert orientation.get_yscale() == "log" and drawn == ["e0 (a)", "tolerance"]  # b is free: no line
    assert "free: b" in [t.get_text() for t in orientation.get_legend().get_texts()]
    asked = [line for line in clearance.get_lines() if line.get_linestyle() == "--"]
    assert len(asked) == 1 and asked[0].get_ydata()[0] == CLEARANCE
    marked = clearance.collections[0].get_offsets()
    np.testing.assert_array_equal(np.asarray(marked)[:, 0], [0, 1])  # k (from 0) of the points too close
    only = tracking_figures(with_goals(5, orientation=False))["tracking_errors.png"]
    assert labels(only)[1] == "clearance [m]" and len(only.axes) == 4
    fig.savefig(tmp_path / "errors.png")


@pytest.fixture(scope="module")
def goal_run(youbot_pair, tmp_path_factory):
    """A 4-point lm run with an orientation target on the first arm and collision avoidance, saved."""
    out = tmp_path_factory.mktemp("goals")
    goals = {"orientation": [Orientation(axis="z", direction=(0.0, 0.0, -1.0)), None], "collision": {"clearance": 0.02}}
    path = coopik.paths.circular(200)[:4]
    return _lm_run(youbot_pair, path, out, **goals), out, path, goals


def _lm_run(robot, path, out, **options) -> coopik.TrackingResult:
    """The goal run's track_path call: lm, seed 5, the paper's relative vector and x0."""
    return coopik.track_path(
        robot, path, paper.RELATIVE, paper.PART1_X0, algorithm="lm", rng=5, progress=False, out=out, **options
    )


def test_a_tracked_run_with_goals_saves_what_it_measured(goal_run):
    result, out, _, _ = goal_run
    assert result.orientation_errors.shape == (4, 2) and np.isnan(result.orientation_errors[:, 1]).all()
    assert np.isfinite(result.orientation_errors[:, 0]).all() and np.isfinite(result.clearance).all()
    loaded = coopik.TrackingResult.load(out)
    assert_same_goals(result, loaded)
    summary = json.loads((out / SUMMARY).read_text())
    assert summary["clearance_min"] == pytest.approx(result.clearance.min(), rel=0, abs=0)
    assert summary["goals"]["collision"]["clearance"] == 0.02


def test_a_tracked_run_with_goals_resumes_with_the_same_goals_and_not_with_others(youbot_pair, goal_run, tmp_path):
    result, out, path, goals = goal_run
    folder = copy_run(out, tmp_path)
    set_completed(folder, 2)
    again = _lm_run(youbot_pair, path, folder, resume=True, **goals)
    np.testing.assert_array_equal(again.x, result.x)
    assert_same_goals(result, again)
    with pytest.raises(ResultsError, match="collision settings"):
        _lm_run(youbot_pair, path, folder, resume=True, orientation=goals["orientation"], collision={"clearance": 0.03})
