"""Tests of coopik.paths.csv_file: paths read from and written to CSV files, and their spec."""

from __future__ import annotations

import numpy as np
import pytest

from coopik import paths
from coopik.exceptions import InputError


def test_csv_round_trip_is_exact(tmp_path):
    p = paths.rose(37)
    file = paths.to_csv(tmp_path / "rose.csv", p)
    assert file.read_text().splitlines()[0] == "x,y,z"
    np.testing.assert_array_equal(paths.from_csv(file), p)


def test_csv_without_header_and_with_comments_and_blank_lines(tmp_path):
    file = tmp_path / "p.csv"
    file.write_text("# a comment\n0.4, -0.2, 0.35\n\n0.8,-0.2,0.35\n")
    np.testing.assert_array_equal(paths.from_csv(file), [[0.4, -0.2, 0.35], [0.8, -0.2, 0.35]])


def test_csv_header_may_reorder_columns_and_add_others(tmp_path):
    file = tmp_path / "p.csv"
    file.write_text("t, Z, X, Y\n0, 0.35, 0.4, -0.2\n1, 0.36, 0.8, 0.2\n")
    np.testing.assert_array_equal(paths.from_csv(file), [[0.4, -0.2, 0.35], [0.8, 0.2, 0.36]])


def test_csv_resampling_by_arclength(tmp_path):
    file = paths.to_csv(tmp_path / "p.csv", [[0, 0, 0], [1, 0, 0], [1, 3, 0]])
    p = paths.from_csv(file, 9, mode="arclength")
    np.testing.assert_allclose(np.linalg.norm(np.diff(p, axis=0), axis=1), 0.5, atol=1e-14)


def test_csv_malformed_row_error_names_the_file_and_the_line(tmp_path):
    file = tmp_path / "bad.csv"
    file.write_text("x,y,z\n0.4,-0.2,0.35\n0.5,oops,0.35\n0.6,0.0,0.35\n")
    with pytest.raises(InputError, match=r"bad\.csv, line 3: .*numbers.*oops"):
        paths.from_csv(file)


def test_csv_row_with_wrong_column_count_names_the_line(tmp_path):
    file = tmp_path / "bad.csv"
    file.write_text("0.4,-0.2,0.35\n0.5,0.35\n")
    with pytest.raises(InputError, match=r"bad\.csv, line 2: expected 3 values"):
        paths.from_csv(file)


def test_csv_non_finite_value_names_the_line(tmp_path):
    file = tmp_path / "bad.csv"
    file.write_text("x,y,z\n0.4,-0.2,0.35\n0.5,nan,0.35\n")
    with pytest.raises(InputError, match=r"line 3: .*finite"):
        paths.from_csv(file)


def test_csv_header_without_xyz_is_an_error_naming_line_1(tmp_path):
    file = tmp_path / "bad.csv"
    file.write_text("a,b,c\n0,0,0\n1,1,1\n")
    with pytest.raises(InputError, match=r"bad\.csv, line 1: expected a header"):
        paths.from_csv(file)


def test_csv_missing_file_is_an_input_error_naming_it(tmp_path):
    with pytest.raises(InputError, match=r"nope\.csv: path file not found"):
        paths.from_csv(tmp_path / "nope.csv")


def test_csv_with_fewer_than_2_points_is_an_input_error(tmp_path):
    file = tmp_path / "one.csv"
    file.write_text("x,y,z\n0.4,-0.2,0.35\n")
    with pytest.raises(InputError, match=r"one\.csv: a path needs at least 2 points, the file has 1"):
        paths.from_csv(file)


def test_csv_errors_name_the_path_argument(tmp_path):
    with pytest.raises(InputError) as info:
        paths.from_csv(tmp_path / "nope.csv")
    assert info.value.name == "path"


def test_csv_spec_reads_its_file_relative_to_the_folder_it_is_given(tmp_path):
    (tmp_path / "data").mkdir()
    paths.to_csv(tmp_path / "data" / "p.csv", paths.rose(30))
    spec = paths.CsvPath(type="csv", file="data/p.csv", points=12, mode="arclength")
    np.testing.assert_array_equal(spec.generate(tmp_path), paths.from_csv(tmp_path / "data" / "p.csv", 12, "arclength"))
    assert spec.point_count() == 12
    assert paths.CsvPath(type="csv", file="data/p.csv").point_count() is None  # only the file tells
