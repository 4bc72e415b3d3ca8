"""Tests of coopik.run.result_files: the rows, their checksums, and reading back the consistent prefix."""

from __future__ import annotations

import csv

import numpy as np
import pytest
from tracking_support import SIX, copy_run, hand_built, keep_rows, solved_run, truncate_last_line

import coopik
from coopik.run.result_files import CHECKSUMS, METRICS, TRAJECTORY, header_line, metric_columns, read_run, rows_text


@pytest.fixture(scope="module")
def tracked6(youbot_pair, tmp_path_factory):
    """An uninterrupted 6-point run, written to disk."""
    return solved_run(youbot_pair, tmp_path_factory, SIX)


@pytest.mark.parametrize("chars", [1, 4, 12])
def test_a_truncated_last_value_of_trajectory_csv_is_dropped_with_a_warning_naming_file_and_line(
    tracked6, tmp_path, chars
):
    reference, folder = tracked6
    out = copy_run(folder, tmp_path)
    truncate_last_line(out / TRAJECTORY, chars)  # e.g. a full disk or a lost write; summary.json says 6
    with pytest.warns(UserWarning, match=rf"{TRAJECTORY} line 7") as caught:
        loaded = coopik.TrackingResult.load(out)
    assert "1 point" in str(caught[0].message)
    assert loaded.completed == 5 and loaded.dropped == 1
    np.testing.assert_array_equal(loaded.x, reference.x[:5])


def test_a_changed_digit_inside_the_trajectory_keeps_only_the_rows_before_it(tracked6, tmp_path):
    reference, folder = tracked6
    out = copy_run(folder, tmp_path)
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
    out = copy_run(folder, tmp_path)
    for name in (TRAJECTORY, METRICS):  # as two runs appending at once would leave them
        lines = (out / name).read_text().splitlines(keepends=True)
        lines[3], lines[4] = lines[4], lines[3]
        (out / name).write_text("".join(lines))
    with pytest.warns(UserWarning, match=r"line 4.*k is 3, expected 2"):
        loaded = coopik.TrackingResult.load(out)
    assert loaded.completed == 2 and loaded.dropped == 4
    np.testing.assert_array_equal(loaded.x, reference.x[:2])


def test_each_metrics_row_ends_with_the_checksums_of_the_trajectory_row_and_of_itself():
    import zlib

    result = hand_built(3)
    trajectory, metrics = rows_text(result, 1, 3)
    t_rows = [line.split(",") for line in trajectory.splitlines()]
    m_rows = [line.split(",") for line in metrics.splitlines()]
    assert [r[0] for r in t_rows] == ["1", "2"] and [r[0] for r in m_rows] == ["1", "2"]
    for t, m in zip(t_rows, m_rows):
        assert len(m) == len(metric_columns(result.end_effectors)) + len(CHECKSUMS)
        assert m[-2] == format(zlib.crc32(",".join(t).encode()), "08x")
        assert m[-1] == format(zlib.crc32(",".join(m[:-1]).encode()), "08x")
        assert [float(v) for v in t[1:]] == result.x[int(t[0])].tolist()  # repr: the floats exactly


def test_a_header_quotes_a_joint_name_that_needs_it():
    assert header_line(["k", "a,b", "c"]) == 'k,"a,b",c\n'
    assert next(csv.reader([header_line(["k", "a,b"])])) == ["k", "a,b"]


def test_read_run_gives_the_fields_of_a_result_and_counts_what_it_dropped(tmp_path):
    result = hand_built(4)
    folder = result.save(tmp_path / "run")
    fields = read_run(folder)
    assert fields["dropped"] == 0 and fields["dropped_note"] == ""
    np.testing.assert_array_equal(fields["x"], result.x)
    keep_rows(folder / METRICS, 2)
    fields = read_run(folder)
    assert fields["dropped"] == 2 and f"{METRICS}: no row for point 2" in fields["dropped_note"]
    assert fields["x"].shape == (2, 2)
