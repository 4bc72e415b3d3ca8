"""Tests of coopik.run.result: TrackingResult, its summary, save and load."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest
from tracking_support import SEED, SIX, M, assert_same_run, hand_built

import coopik
from coopik.exceptions import ResultsError
from coopik.run.result_files import METRICS, SUMMARY, TRAJECTORY
from coopik.solvers import SolvedPoints


def test_results_folder_holds_csvs_and_a_summary_as_the_run_goes(tracked):
    result, out = tracked
    for name in (TRAJECTORY, METRICS, SUMMARY):
        assert (out / name).is_file()
    summary = json.loads((out / SUMMARY).read_text())
    assert summary["status"] == "complete" and summary["completed"] == M and summary["seed"] == SEED
    assert summary["joint_names"] == result.joint_names
    assert summary["points_below_tolerance"] == M
    header = (out / TRAJECTORY).read_text().splitlines()[0].split(",")
    assert header == ["k"] + result.joint_names


def test_save_load_round_trip_gives_equal_arrays(tracked, tmp_path):
    result, _ = tracked
    folder = result.save(tmp_path / "saved")
    loaded = coopik.TrackingResult.load(folder)
    assert_same_run(result, loaded, time_too=True)
    np.testing.assert_array_equal(loaded.path, result.path)
    np.testing.assert_array_equal(loaded.relative, result.relative)
    np.testing.assert_array_equal(loaded.x0, result.x0)
    assert loaded.joint_names == result.joint_names and loaded.end_effectors == result.end_effectors
    assert loaded.algorithm == "sde" and loaded.seed == SEED
    assert loaded.settings == result.settings and loaded.objective == result.objective


def test_folder_written_while_tracking_loads_equal_to_the_returned_result(tracked):
    result, out = tracked
    assert_same_run(result, coopik.TrackingResult.load(out), time_too=True)


def test_loaded_result_rebuilds_its_robot_from_the_saved_model(tracked):
    result, out = tracked
    loaded = coopik.TrackingResult.load(out)
    robot = loaded.robot()
    assert robot.joint_names == result.joint_names
    np.testing.assert_allclose(robot.positions(loaded.x), loaded.positions, atol=1e-12)


def test_load_of_a_folder_without_summary_raises_results_error(tmp_path):
    (tmp_path / TRAJECTORY).write_text("k,a\n0,1.0\n")
    with pytest.raises(ResultsError, match=SUMMARY):
        coopik.TrackingResult.load(tmp_path)
    with pytest.raises(ResultsError):
        coopik.TrackingResult.load(tmp_path / "does_not_exist")


@pytest.mark.parametrize("end_effectors", ["missing", [], None])
def test_load_of_a_summary_without_end_effectors_raises_results_error(tracked6, tmp_path, end_effectors):
    _, folder = tracked6
    out = tmp_path / "bad"
    shutil.copytree(folder, out)
    summary = json.loads((out / SUMMARY).read_text())
    if end_effectors == "missing":
        del summary["end_effectors"]
    else:
        summary["end_effectors"] = end_effectors
    (out / SUMMARY).write_text(json.dumps(summary))
    with pytest.raises(ResultsError):
        coopik.TrackingResult.load(out)


def test_a_consistent_folder_loads_without_warning_and_with_nothing_dropped(tracked6, recwarn):
    reference, folder = tracked6
    loaded = coopik.TrackingResult.load(folder)
    assert loaded.dropped == 0 and loaded.completed == SIX
    assert not [w for w in recwarn if issubclass(w.category, UserWarning)]


def test_a_hand_built_result_round_trips_through_its_folder(tmp_path):
    result = hand_built(4)
    loaded = coopik.TrackingResult.load(result.save(tmp_path / "run"))
    assert_same_run(result, loaded, time_too=True)
    assert loaded.phase.tolist() == ["local"] * 4 and loaded.model is None
    with pytest.raises(ResultsError, match="robot model"):
        loaded.robot()


def test_the_summary_counts_what_the_result_holds():
    result = hand_built(4)
    summary = result.summary()
    assert summary["status"] == "partial" and summary["points"] == 5 and summary["completed"] == 4
    assert summary["points_missing_tolerance"] == [1, 3] and summary["points_below_tolerance"] == 2
    assert summary["phases"]["local"] == 4 and sum(summary["phases"].values()) == 4
    np.testing.assert_allclose(list(summary["rms_error"].values()), result.rms)
    json.dumps(summary)  # plain data


def test_add_points_appends_a_chunk_and_keep_first_cuts_back(youbot_pair):
    result = hand_built(2, ("mm1_tool", "mm2_tool"), tuple(youbot_pair.joint_names))
    lower, upper = youbot_pair.bounds
    x = np.vstack([youbot_pair.middle, upper + 1.0])  # the second outside the bounds
    solved = SolvedPoints(
        x=x,
        errors=np.zeros((2, 2)),
        motion=np.ones(2),
        max_step=np.ones(2),
        found=np.array([True, True]),
        generations=np.zeros(2, dtype=int),
        evaluations=np.ones(2, dtype=int),
        time=np.ones(2),
        fun=np.zeros(2),
        phase=np.array(["global", "global"]),
    )
    result.add_points(solved, youbot_pair.positions(x), lower, upper)
    assert result.completed == 4 and result.in_bounds.tolist() == [True, True, True, False]
    np.testing.assert_array_equal(result.x[2:], x)
    result.keep_first(3)
    assert result.completed == 3 and result.positions.shape == (3, 2, 3) and result.phase.tolist()[-1] == "global"
