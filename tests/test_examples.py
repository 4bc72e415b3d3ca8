"""The example scripts run as written and print (and write) what they promise."""

import runpy
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


@pytest.mark.parametrize(
    "script, expected, written",
    [
        ("solve_one_point.py", "found: True", None),
        ("track_circle_and_export.py", "points within tolerance: 200 of 200", "results/example_circle/animation.html"),
        ("compare_algorithms.py", "kabc", None),
    ],
)
def test_example_script_runs_and_reports(script, expected, written, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)  # the scripts write results/ into the working folder
    runpy.run_path(str(EXAMPLES / script), run_name="__main__")
    assert expected in capsys.readouterr().out
    if written is not None:
        assert (tmp_path / written).stat().st_size > 100_000
