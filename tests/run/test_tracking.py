"""Tests of coopik.run.tracking: path tracking (paper Fig. 4), interrupt and resume."""

from __future__ import annotations

import csv
import json
import shutil

import numpy as np
import pytest
from tracking_support import (
    SEED,
    SIX,
    M,
    assert_same_run,
    circle,
    copy_run,
    keep_rows,
    set_completed,
    track,
    truncate_last_line,
)

import coopik
from coopik import paper
from coopik.exceptions import InputError, ResultsError
from coopik.run.result_files import METRICS, SUMMARY, TRAJECTORY


@pytest.fixture(scope="module")
def circle10():
    return circle(M)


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


@pytest.mark.parametrize("point_5_rows", ["kept", "dropped"])
def test_resume_after_a_torn_last_row_completes_identical_to_an_uninterrupted_run(
    tracked6, youbot_pair, circle10, tmp_path, point_5_rows
):
    reference, folder = tracked6
    out = tmp_path / "torn"
    shutil.copytree(folder, out)
    if point_5_rows == "dropped":  # interrupted while writing point 5's trajectory row
        keep_rows(out / TRAJECTORY, 5)
        keep_rows(out / METRICS, 5)
    with open(out / TRAJECTORY, "a", newline="") as f:
        f.write("5,0.12")
    set_completed(out, 5)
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
    set_completed(out, 3)
    narrower = coopik.CooperativeRobot.load("youbots", ["mm1_tool", "mm2_tool"], bounds={"mm1_base_x": (-1.5, 1.5)})
    with pytest.raises(ResultsError, match="robot model"):
        track(narrower, circle10[:SIX], paper.RELATIVE, paper.PART1_X0, rng=SEED, progress=False, out=out, resume=True)
    assert coopik.TrackingResult.load(out).completed == 3  # the folder is left as it was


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


def test_resume_after_a_truncated_trajectory_row_recomputes_that_point_and_reports_it_dropped(
    tracked6, youbot_pair, circle10, tmp_path
):
    reference, folder = tracked6
    out = copy_run(folder, tmp_path)
    truncate_last_line(out / TRAJECTORY, 3)
    with pytest.warns(UserWarning, match="dropped"):
        resumed, seen = _resume6(youbot_pair, circle10, out)
    assert seen == [5] and resumed.dropped == 1
    assert_same_run(reference, resumed)
    assert_same_run(reference, coopik.TrackingResult.load(out))


def test_resume_after_metrics_csv_lost_its_last_row_recomputes_that_point_instead_of_refusing(
    tracked6, youbot_pair, circle10, tmp_path
):
    reference, folder = tracked6
    out = copy_run(folder, tmp_path)
    keep_rows(out / METRICS, SIX - 1)  # trajectory.csv keeps 6 rows, summary.json says 6
    with pytest.warns(UserWarning, match=rf"{METRICS}.*point 5"):
        assert coopik.TrackingResult.load(out).completed == 5
    with pytest.warns(UserWarning):
        resumed, seen = _resume6(youbot_pair, circle10, out)
    assert seen == [5] and resumed.dropped == 1
    assert_same_run(reference, resumed)
    for name in (TRAJECTORY, METRICS):
        with open(out / name, newline="") as f:
            assert [r[0] for r in list(csv.reader(f))[1:]] == [str(k) for k in range(SIX)], name


def test_a_folder_whose_summary_counts_no_point_yet_loads_empty_and_resumes_from_point_0(
    tracked6, youbot_pair, circle10, tmp_path
):
    reference, folder = tracked6
    out = copy_run(folder, tmp_path)
    set_completed(out, 0)  # a run killed after its first rows, before its first checkpoint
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
    out = copy_run(folder, tmp_path)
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


def test_a_tracked_point_rescued_by_the_global_search_is_labelled_global(youbot_pair):
    # two reach steps and no restart: the first point, 0.24 m of base travel from x0, is out of the
    # local solver's reach and falls to the global search; the rest follow from their neighbours
    local = dict(restarts=0, max_iterations=2)
    path = coopik.paths.circular(20)
    x0 = paper.x0(1)
    res = coopik.track_path(
        youbot_pair,
        path,
        paper.RELATIVE,
        x0,
        "hybrid",
        coopik.make_settings("hybrid", global_rounds=1, **local),
        progress=False,
    )
    assert res.found.all() and (res.phase == "global").sum() >= 1
    lm = coopik.make_settings("lm", **local)
    for k, phase in enumerate(res.phase):
        x_prev = x0 if k == 0 else res.x[k - 1]
        alone = coopik.solve_ik(youbot_pair, path[k], paper.RELATIVE, x_prev, "lm", lm)
        # no restarts: lm alone reaches a point from its first start ("local") or the global search did
        assert phase == ("local" if alone.found else "global"), (k, phase)
