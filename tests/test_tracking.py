"""Tests of coopik.tracking: path tracking (paper Fig. 4), results on disk, interrupt and resume."""

from __future__ import annotations

import csv
import json
import shutil

import numpy as np
import pytest

import coopik
from coopik import paper
from coopik.exceptions import InputError, ResultsError
from coopik.tracking import METRICS, SUMMARY, TRAJECTORY

M = 10
SEED = 5
ARRAYS = ("x", "errors", "positions", "motion", "max_step", "generations", "evaluations", "found", "in_bounds")


def track(*args, **kwargs):
    """``track_path`` with the paper's ``sde``, solved one point at a time (the per-point semantics
    of saving, interrupting and resuming; the batched solvers are tested below)."""
    kwargs.setdefault("algorithm", "sde")
    return coopik.track_path(*args, **kwargs)


@pytest.fixture(scope="module")
def circle10():
    return coopik.paths.circular(200)[:M]


@pytest.fixture(scope="module")
def tracked(youbot_pair, circle10, tmp_path_factory):
    """An uninterrupted run of the first 10 circle points, written to disk as it goes."""
    out = tmp_path_factory.mktemp("uninterrupted")
    result = track(youbot_pair, circle10, paper.RELATIVE, paper.PART1_X0, rng=SEED, progress=False, out=out)
    return result, out


def assert_same_run(a, b, *, time_too=False):
    for name in ARRAYS + (("time",) if time_too else ()):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


def test_first_10_circle_points_are_all_found_with_rms_below_1e4(tracked, youbot_pair, circle10):
    result, _ = tracked
    assert result.completed == result.n_points == M
    assert result.found.all() and result.in_bounds.all()
    assert np.all(result.rms < 1e-4)
    assert result.x.shape == (M, 16) and result.errors.shape == (M, 2)
    # the errors are the real distances to p1*(k) and p1*(k) + relative
    P = youbot_pair.positions(result.x)
    np.testing.assert_allclose(result.positions, P, atol=1e-12)
    targets = np.stack([circle10, circle10 + paper.RELATIVE[0]], axis=1)
    np.testing.assert_allclose(result.errors, np.linalg.norm(P - targets, axis=2), atol=1e-12)
    np.testing.assert_allclose(result.targets, targets, atol=0)
    assert result.failed.size == 0


def test_motion_and_max_step_are_consistent_with_x(tracked, youbot_pair):
    result, _ = tracked
    lower, upper = youbot_pair.bounds
    previous = np.vstack([paper.PART1_X0, np.clip(result.x[:-1], lower, upper)])
    step = result.x - previous
    np.testing.assert_allclose(result.motion, np.linalg.norm(step, axis=1), rtol=1e-12)
    np.testing.assert_allclose(result.max_step, np.abs(step).max(axis=1), rtol=1e-12)
    # after the first step from x0, consecutive points 6 mm apart need small motions (§5.5)
    assert np.all(result.motion[1:] < 0.2)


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


def test_same_seed_without_output_folder_gives_identical_results(tracked, youbot_pair, circle10):
    result, _ = tracked
    again = track(youbot_pair, circle10, paper.RELATIVE, paper.PART1_X0, rng=SEED, progress=False)
    assert_same_run(result, again)


def _interrupt_at(k_stop):
    def on_point(k, sol):
        if k == k_stop:
            raise KeyboardInterrupt

    return on_point


def test_interrupted_run_keeps_points_0_to_4_and_resume_matches_the_uninterrupted_run(
    tracked, youbot_pair, circle10, tmp_path
):
    reference, _ = tracked
    out = tmp_path / "interrupted"
    with pytest.raises(KeyboardInterrupt):
        track(
            youbot_pair,
            circle10,
            paper.RELATIVE,
            paper.PART1_X0,
            rng=SEED,
            progress=False,
            out=out,
            on_point=_interrupt_at(4),
        )
    partial = coopik.TrackingResult.load(out)
    assert partial.completed == 5
    assert json.loads((out / SUMMARY).read_text())["status"] == "partial"
    np.testing.assert_array_equal(partial.x, reference.x[:5])

    seen = []
    resumed = track(
        youbot_pair,
        circle10,
        paper.RELATIVE,
        paper.PART1_X0,
        rng=SEED,
        progress=False,
        out=out,
        resume=True,
        on_point=lambda k, sol: seen.append(k),
    )
    assert seen == list(range(5, M))  # only the missing points are solved again
    assert resumed.completed == M
    assert_same_run(reference, resumed)
    assert_same_run(reference, coopik.TrackingResult.load(out))
    assert json.loads((out / SUMMARY).read_text())["status"] == "complete"


def test_resume_with_a_different_seed_raises_results_error(youbot_pair, circle10, tmp_path):
    out = tmp_path / "run"
    with pytest.raises(KeyboardInterrupt):
        track(
            youbot_pair,
            circle10,
            paper.RELATIVE,
            paper.PART1_X0,
            rng=SEED,
            progress=False,
            out=out,
            on_point=_interrupt_at(1),
        )
    with pytest.raises(ResultsError, match="seed"):
        track(youbot_pair, circle10, paper.RELATIVE, paper.PART1_X0, rng=SEED + 1, progress=False, out=out, resume=True)
    # the folder is left as it was
    assert coopik.TrackingResult.load(out).completed == 2


def test_resume_with_a_different_path_raises_results_error(youbot_pair, circle10, tmp_path):
    out = tmp_path / "run"
    with pytest.raises(KeyboardInterrupt):
        track(
            youbot_pair,
            circle10,
            paper.RELATIVE,
            paper.PART1_X0,
            rng=SEED,
            progress=False,
            out=out,
            on_point=_interrupt_at(0),
        )
    with pytest.raises(ResultsError, match="path"):
        track(
            youbot_pair,
            circle10 + [0.01, 0.0, 0.0],
            paper.RELATIVE,
            paper.PART1_X0,
            rng=SEED,
            progress=False,
            out=out,
            resume=True,
        )


def test_load_of_a_folder_without_summary_raises_results_error(tmp_path):
    (tmp_path / TRAJECTORY).write_text("k,a\n0,1.0\n")
    with pytest.raises(ResultsError, match=SUMMARY):
        coopik.TrackingResult.load(tmp_path)
    with pytest.raises(ResultsError):
        coopik.TrackingResult.load(tmp_path / "does_not_exist")


def test_bad_path_and_unreachable_points_fail_before_any_solve(youbot_pair, circle10, tmp_path):
    with pytest.raises(InputError, match="shape"):
        track(youbot_pair, circle10[:, :2], paper.RELATIVE, paper.PART1_X0, progress=False)
    bad = circle10.copy()
    bad[3, 1] = np.nan
    with pytest.raises(InputError, match="3"):
        track(youbot_pair, bad, paper.RELATIVE, paper.PART1_X0, progress=False)
    far = circle10.copy()
    far[7] = [30.0, 0.0, 0.35]
    out = tmp_path / "never"
    with pytest.raises(InputError, match="reach"):
        track(youbot_pair, far, paper.RELATIVE, paper.PART1_X0, progress=False, out=out)
    assert not (out / SUMMARY).exists()


# ---- torn rows, mismatched robots, bad summaries and inputs -----------------------------------

SIX = 6


@pytest.fixture(scope="module")
def tracked6(youbot_pair, circle10, tmp_path_factory):
    """An uninterrupted 6-point run, written to disk."""
    out = tmp_path_factory.mktemp("six")
    result = track(youbot_pair, circle10[:SIX], paper.RELATIVE, paper.PART1_X0, rng=SEED, progress=False, out=out)
    return result, out


def _set_completed(folder, k):
    summary = json.loads((folder / SUMMARY).read_text())
    summary["completed"] = k
    (folder / SUMMARY).write_text(json.dumps(summary))


def _keep_rows(path, k):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    with open(path, "w", newline="") as f:
        csv.writer(f).writerows(rows[: 1 + k])


@pytest.mark.parametrize("point_5_rows", ["kept", "dropped"])
def test_resume_after_a_torn_last_row_completes_identical_to_an_uninterrupted_run(
    tracked6, youbot_pair, circle10, tmp_path, point_5_rows
):
    reference, folder = tracked6
    out = tmp_path / "torn"
    shutil.copytree(folder, out)
    if point_5_rows == "dropped":  # interrupted while writing point 5's trajectory row
        _keep_rows(out / TRAJECTORY, 5)
        _keep_rows(out / METRICS, 5)
    with open(out / TRAJECTORY, "a", newline="") as f:
        f.write("5,0.12")
    _set_completed(out, 5)
    assert coopik.TrackingResult.load(out).completed == 5  # the torn row is not trusted

    seen = []
    resumed = track(
        youbot_pair,
        circle10[:SIX],
        paper.RELATIVE,
        paper.PART1_X0,
        rng=SEED,
        progress=False,
        out=out,
        resume=True,
        on_point=lambda k, sol: seen.append(k),
    )
    assert seen == [5]
    assert_same_run(reference, resumed)
    assert_same_run(reference, coopik.TrackingResult.load(out))
    for name in (TRAJECTORY, METRICS):
        with open(out / name, newline="") as f:
            rows = [r for r in csv.reader(f) if r]
        assert [r[0] for r in rows[1:]] == [str(k) for k in range(SIX)], name  # no torn row left
        assert all(len(r) == len(rows[0]) for r in rows), name
    assert json.loads((out / SUMMARY).read_text())["status"] == "complete"


def test_resume_with_a_robot_of_different_bounds_raises_results_error_naming_the_robot_model(
    tracked6, circle10, tmp_path
):
    _, folder = tracked6
    out = tmp_path / "run"
    shutil.copytree(folder, out)
    _set_completed(out, 3)
    narrower = coopik.CooperativeRobot.load("youbots", ["mm1_tool", "mm2_tool"], bounds={"mm1_base_x": (-1.5, 1.5)})
    with pytest.raises(ResultsError, match="robot model"):
        track(narrower, circle10[:SIX], paper.RELATIVE, paper.PART1_X0, rng=SEED, progress=False, out=out, resume=True)
    assert coopik.TrackingResult.load(out).completed == 3  # the folder is left as it was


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


def test_x0_outside_the_bounds_raises_input_error_naming_x0_and_the_joint_and_writes_nothing(
    youbot_pair, circle10, tmp_path
):
    x0 = paper.x0(1)
    x0[12] = -0.3  # mm2_arm_joint_2, lower bound 0
    out = tmp_path / "never"
    with pytest.raises(InputError, match="x0") as err:
        track(youbot_pair, circle10[:2], paper.RELATIVE, x0, progress=False, out=out)
    assert "mm2_arm_joint_2" in str(err.value) and "mm1_arm_joint_2" not in str(err.value)
    assert not out.exists()


@pytest.mark.parametrize("rng", [-1, 1.5])
def test_negative_or_fractional_seed_raises_input_error(youbot_pair, circle10, tmp_path, rng):
    out = tmp_path / "never"
    with pytest.raises(InputError, match="rng"):
        track(youbot_pair, circle10[:2], paper.RELATIVE, paper.PART1_X0, rng=rng, progress=False, out=out)
    assert not out.exists()


def test_flat_relative_vector_tracks_like_the_one_row_array(youbot_pair, circle10):
    nested = track(youbot_pair, circle10[:2], [[0.0, -0.5, 0.0]], paper.PART1_X0, rng=SEED, progress=False)
    flat = track(youbot_pair, circle10[:2], [0.0, -0.5, 0.0], paper.PART1_X0, rng=SEED, progress=False)
    assert flat.relative.shape == (1, 3)
    np.testing.assert_array_equal(flat.relative, nested.relative)
    assert_same_run(nested, flat)


def test_relative_of_two_numbers_raises_input_error(youbot_pair, circle10):
    with pytest.raises(InputError, match="relative"):
        track(youbot_pair, circle10[:2], [0.0, 0.5], paper.PART1_X0, progress=False)


# ---- corrupted rows: the consistent prefix is kept, and said so ---------------------------------


def _copy(folder, tmp_path, name="copy"):
    out = tmp_path / name
    shutil.copytree(folder, out)
    return out


def _truncate_last_line(path, chars):
    text = path.read_text().rstrip("\n")
    path.write_text(text[:-chars])


def _resume6(youbot_pair, circle10, out):
    seen = []
    resumed = track(
        youbot_pair,
        circle10[:SIX],
        paper.RELATIVE,
        paper.PART1_X0,
        rng=SEED,
        progress=False,
        out=out,
        resume=True,
        on_point=lambda k, sol: seen.append(k),
    )
    return resumed, seen


@pytest.mark.parametrize("chars", [1, 4, 12])
def test_a_truncated_last_value_of_trajectory_csv_is_dropped_with_a_warning_naming_file_and_line(
    tracked6, tmp_path, chars
):
    reference, folder = tracked6
    out = _copy(folder, tmp_path)
    _truncate_last_line(out / TRAJECTORY, chars)  # e.g. a full disk or a lost write; summary.json says 6
    with pytest.warns(UserWarning, match=rf"{TRAJECTORY} line 7") as caught:
        loaded = coopik.TrackingResult.load(out)
    assert "1 point" in str(caught[0].message)
    assert loaded.completed == 5 and loaded.dropped == 1
    np.testing.assert_array_equal(loaded.x, reference.x[:5])


def test_resume_after_a_truncated_trajectory_row_recomputes_that_point_and_reports_it_dropped(
    tracked6, youbot_pair, circle10, tmp_path
):
    reference, folder = tracked6
    out = _copy(folder, tmp_path)
    _truncate_last_line(out / TRAJECTORY, 3)
    with pytest.warns(UserWarning, match="dropped"):
        resumed, seen = _resume6(youbot_pair, circle10, out)
    assert seen == [5] and resumed.dropped == 1
    assert_same_run(reference, resumed)
    assert_same_run(reference, coopik.TrackingResult.load(out))


def test_resume_after_metrics_csv_lost_its_last_row_recomputes_that_point_instead_of_refusing(
    tracked6, youbot_pair, circle10, tmp_path
):
    reference, folder = tracked6
    out = _copy(folder, tmp_path)
    _keep_rows(out / METRICS, SIX - 1)  # trajectory.csv keeps 6 rows, summary.json says 6
    with pytest.warns(UserWarning, match=rf"{METRICS}.*point 5"):
        assert coopik.TrackingResult.load(out).completed == 5
    with pytest.warns(UserWarning):
        resumed, seen = _resume6(youbot_pair, circle10, out)
    assert seen == [5] and resumed.dropped == 1
    assert_same_run(reference, resumed)
    for name in (TRAJECTORY, METRICS):
        with open(out / name, newline="") as f:
            assert [r[0] for r in list(csv.reader(f))[1:]] == [str(k) for k in range(SIX)], name


def test_a_changed_digit_inside_the_trajectory_keeps_only_the_rows_before_it(tracked6, tmp_path):
    reference, folder = tracked6
    out = _copy(folder, tmp_path)
    lines = (out / TRAJECTORY).read_text().splitlines(keepends=True)
    head, last = lines[4].rsplit(",", 1)  # point 3, line 5
    digit = next(i for i in range(len(last) - 1, -1, -1) if last[i].isdigit())
    lines[4] = head + "," + last[:digit] + str((int(last[digit]) + 1) % 10) + last[digit + 1 :]
    (out / TRAJECTORY).write_text("".join(lines))
    with pytest.warns(UserWarning, match=rf"{TRAJECTORY} line 5") as caught:
        loaded = coopik.TrackingResult.load(out)
    assert "3 point" in str(caught[0].message)  # points 3, 4 and 5
    assert loaded.completed == 3 and loaded.dropped == 3
    np.testing.assert_array_equal(loaded.x, reference.x[:3])


def test_rows_out_of_order_in_both_files_keep_the_prefix_where_k_counts_0_1_2(tracked6, tmp_path):
    reference, folder = tracked6
    out = _copy(folder, tmp_path)
    for name in (TRAJECTORY, METRICS):  # as two runs appending at once would leave them
        lines = (out / name).read_text().splitlines(keepends=True)
        lines[3], lines[4] = lines[4], lines[3]
        (out / name).write_text("".join(lines))
    with pytest.warns(UserWarning, match=r"line 4.*k is 3, expected 2"):
        loaded = coopik.TrackingResult.load(out)
    assert loaded.completed == 2 and loaded.dropped == 4
    np.testing.assert_array_equal(loaded.x, reference.x[:2])


def test_a_consistent_folder_loads_without_warning_and_with_nothing_dropped(tracked6, recwarn):
    reference, folder = tracked6
    loaded = coopik.TrackingResult.load(folder)
    assert loaded.dropped == 0 and loaded.completed == SIX
    assert not [w for w in recwarn if issubclass(w.category, UserWarning)]


def test_a_folder_whose_summary_counts_no_point_yet_loads_empty_and_resumes_from_point_0(
    tracked6, youbot_pair, circle10, tmp_path
):
    reference, folder = tracked6
    out = _copy(folder, tmp_path)
    _set_completed(out, 0)  # a run killed after its first rows, before its first checkpoint
    loaded = coopik.TrackingResult.load(out)
    assert loaded.completed == 0 and loaded.dropped == 0
    assert loaded.x.shape == (0, 16) and loaded.positions.shape == (0, 2, 3)
    resumed, seen = _resume6(youbot_pair, circle10, out)
    assert seen == list(range(SIX))
    assert_same_run(reference, resumed)


def test_a_folder_written_before_checksums_and_model_hashes_loads_but_is_not_resumed(
    tracked6, youbot_pair, circle10, tmp_path, recwarn
):
    reference, folder = tracked6
    out = _copy(folder, tmp_path)
    with open(out / METRICS, newline="") as f:
        rows = list(csv.reader(f))
    assert rows[0][-2:] == ["trajectory_crc32", "crc32"]
    with open(out / METRICS, "w", newline="") as f:
        csv.writer(f).writerows(r[:-2] for r in rows)
    summary = json.loads((out / SUMMARY).read_text())
    del summary["model_hash"]
    (out / SUMMARY).write_text(json.dumps(summary))
    loaded = coopik.TrackingResult.load(out)
    assert_same_run(reference, loaded, time_too=True)
    assert not [w for w in recwarn if issubclass(w.category, UserWarning)]
    with pytest.raises(ResultsError, match="records no model hash"):
        track(
            youbot_pair, circle10[:SIX], paper.RELATIVE, paper.PART1_X0, rng=SEED, progress=False, out=out, resume=True
        )
