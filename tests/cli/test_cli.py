"""Tests of the ``coopik`` command (coopik.cli.commands.main), and one real call of the executable."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pinocchio as pin
import pytest
from task_support import coarse

from coopik.cli import commands as cli
from coopik.model.robot import youbots_xacro_path

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "tasks"

YOUBOT_VARIABLES = [
    f"{p}{j}"
    for p in ("mm1_", "mm2_")
    for j in ("base_x", "base_y", "base_theta", *(f"arm_joint_{i}" for i in range(1, 6)))
]
COMMANDS = ("track", "view", "info", "urdf", "study")


def run(capsys, *argv):
    code = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def assert_clean_error(err: str, *fragments: str) -> None:
    assert "Traceback" not in err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1, err
    assert lines[0].startswith("coopik ")
    for fragment in fragments:
        assert fragment in lines[0]


# ---- info ------------------------------------------------------------------------------------------


def test_info_prints_the_16_youbot_variables_in_order_with_bounds(capsys):
    code, out, _ = run(capsys, "info")
    assert code == 0
    assert "D = 16" in out
    positions = [out.index(f" {name} ") for name in YOUBOT_VARIABLES]
    assert positions == sorted(positions)
    assert "mm1_tool" in out and "mm2_tool" in out
    assert "2.705260" in out  # θ2's upper bound, Proposal B


def test_info_on_a_missing_file_exits_2_with_one_line_naming_it(capsys, tmp_path):
    missing = tmp_path / "nowhere.urdf"
    code, out, err = run(capsys, "info", missing)
    assert code == 2
    assert_clean_error(err, "nowhere.urdf")


def test_info_with_an_unknown_end_effector_exits_2_naming_the_frame(capsys):
    code, _, err = run(capsys, "info", "tiago_dual", "--end-effectors", "nope")
    assert code == 2
    assert_clean_error(err, "nope")
    assert "arm_left_tool_link" in err  # the message lists the frames


def test_info_lists_the_algorithms(capsys):
    code, out, _ = run(capsys, "info", "--algorithms")
    assert code == 0
    for name in ("sde", "de", "cfpso", "fpa", "kabc"):
        assert name in out


def test_info_of_a_model_without_end_effectors_lists_its_joints_and_frames(capsys, tmp_path):
    urdf = tmp_path / "pair.urdf"
    assert run(capsys, "urdf", youbots_xacro_path(), "-o", urdf)[0] == 0
    code, out, _ = run(capsys, "info", urdf)
    assert code == 0
    assert "mm2_arm_joint_5" in out and "mm1_tool" in out


# ---- urdf ------------------------------------------------------------------------------------------


def test_urdf_writes_a_file_that_pinocchio_loads(capsys, tmp_path):
    out_file = tmp_path / "coop_youbots.urdf"
    code, out, _ = run(capsys, "urdf", youbots_xacro_path(), "-o", out_file)
    assert code == 0 and str(out_file) in out
    model = pin.buildModelFromUrdf(str(out_file))
    assert model.nq == 16
    assert model.existFrame("mm1_tool") and model.existFrame("mm2_tool")
    assert list(model.names)[1:] == YOUBOT_VARIABLES


BAD_XACRO = '<robot name="x" xmlns:xacro="http://www.ros.org/wiki/xacro"><link name="${nope}"/></robot>'


def test_urdf_on_a_broken_xacro_exits_2_naming_file_and_property_without_traceback(capsys, tmp_path):
    bad = tmp_path / "bad.xacro"
    bad.write_text(BAD_XACRO)
    code, _, err = run(capsys, "urdf", bad, "-o", tmp_path / "out.urdf")
    assert code == 2
    assert "Traceback" not in err
    assert err.startswith("coopik urdf: error: ") and "bad.xacro" in err and "nope" in err
    assert not (tmp_path / "out.urdf").exists()


def test_urdf_on_a_broken_xacro_prints_a_one_line_message(capsys, tmp_path):
    bad = tmp_path / "bad.xacro"
    bad.write_text(BAD_XACRO)
    code, _, err = run(capsys, "urdf", bad, "-o", tmp_path / "out.urdf")
    assert code == 2
    assert_clean_error(err, "bad.xacro", "nope")


# ---- track -----------------------------------------------------------------------------------------


def test_track_circular_5_points_exits_0_and_writes_the_results(capsys, tmp_path):
    out_dir = tmp_path / "circ"
    code, out, err = run(
        capsys,
        "track",
        coarse(EXAMPLES / "circular.yaml", tmp_path),
        "--points",
        5,
        "--out",
        out_dir,
        "--no-html",
        "--no-progress",
    )
    assert code == 0, err
    for name in ("trajectory.csv", "metrics.csv", "summary.json"):
        assert (out_dir / name).is_file()
    assert not (out_dir / "animation.html").exists()
    summary = json.loads((out_dir / "summary.json").read_text())
    assert summary["status"] == "complete" and summary["completed"] == 5
    assert summary["points_below_tolerance"] == 5
    assert summary["seed"] == 1 and summary["algorithm"] == "sde"
    assert "RMS" in out


def test_track_overrides_seed_and_algorithm(capsys, tmp_path):
    out_dir = tmp_path / "de"
    code, _, err = run(
        capsys,
        "track",
        EXAMPLES / "circular.yaml",
        "--points",
        2,
        "--out",
        out_dir,
        "--seed",
        4,
        "--algorithm",
        "de",
        "--no-html",
        "--no-plots",
        "--no-progress",
    )
    assert code in (0, 1), err
    summary = json.loads((out_dir / "summary.json").read_text())
    assert summary["seed"] == 4 and summary["algorithm"] == "de"


def test_track_writes_animation_html_without_no_html(capsys, tmp_path):
    out_dir = tmp_path / "anim"
    code, _, err = run(
        capsys,
        "track",
        coarse(EXAMPLES / "circular.yaml", tmp_path),
        "--points",
        3,
        "--out",
        out_dir,
        "--no-plots",
        "--no-progress",
    )
    assert code == 0, err
    html = out_dir / "animation.html"
    assert html.is_file() and html.stat().st_size > 1000


def test_track_exits_1_and_lists_the_points_that_missed_the_tolerance(capsys, tmp_path):
    task = tmp_path / "starved.yaml"
    text = (EXAMPLES / "circular.yaml").read_text().replace("max_generations: 1000", "max_generations: 1")
    assert "max_generations: 1\n" in text or "max_generations: 1 " in text
    task.write_text(text)
    code, out, _ = run(
        capsys, "track", task, "--points", 3, "--out", tmp_path / "o", "--no-html", "--no-plots", "--no-progress"
    )
    assert code == 1
    assert "missed the tolerance" in out


def test_track_with_a_malformed_yaml_task_exits_2_naming_the_file(capsys, tmp_path):
    task = tmp_path / "broken.yaml"
    task.write_text("robot:\n  model: youbots\n  end_effectors: [mm1_tool, mm2_tool\ntask: {\n")
    code, _, err = run(capsys, "track", task, "--out", tmp_path / "o", "--no-html", "--no-progress")
    assert code == 2
    assert_clean_error(err, "broken.yaml")


def test_track_with_a_task_that_breaks_the_schema_exits_2_naming_the_field(capsys, tmp_path):
    task = tmp_path / "typo.yaml"
    task.write_text((EXAMPLES / "circular.yaml").read_text().replace("algorithm: sde", "algorithmm: sde"))
    code, _, err = run(capsys, "track", task, "--out", tmp_path / "o", "--no-html", "--no-progress")
    assert code == 2
    assert_clean_error(err, "algorithmm")


def test_track_of_a_missing_task_file_exits_2(capsys, tmp_path):
    code, _, err = run(capsys, "track", tmp_path / "none.yaml", "--no-html")
    assert code == 2
    assert_clean_error(err, "none.yaml")


def test_track_with_an_unknown_algorithm_exits_2_listing_the_names(capsys, tmp_path):
    code, _, err = run(
        capsys,
        "track",
        EXAMPLES / "circular.yaml",
        "--algorithm",
        "simplex",
        "--out",
        tmp_path / "o",
        "--no-html",
        "--no-progress",
    )
    assert code == 2
    assert_clean_error(err, "simplex", "sde", "kabc")


def test_view_of_a_folder_without_results_exits_2(capsys, tmp_path):
    code, _, err = run(capsys, "view", tmp_path, "--html", tmp_path / "a.html")
    assert code == 2
    assert_clean_error(err, "summary.json")


# ---- help --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("command", COMMANDS)
def test_help_of_every_command_exits_0_and_shows_its_usage(capsys, command):
    with pytest.raises(SystemExit) as exc:
        cli.main([command, "--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith(f"usage: coopik {command}")


def test_top_level_help_lists_every_command(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    for command in COMMANDS:
        assert command in out


def test_no_command_prints_help_and_exits_2(capsys):
    code, out, _ = run(capsys)
    assert code == 2 and "usage: coopik" in out


# ---- the real executable -------------------------------------------------------------------------


def _executable() -> str:
    beside = Path(sys.executable).with_name("coopik")
    found = str(beside) if beside.is_file() else shutil.which("coopik")
    if found is None:
        pytest.skip("the coopik executable is not installed")
    return found


def test_executable_exits_2_on_a_missing_model_without_a_traceback(tmp_path):
    proc = subprocess.run(
        [_executable(), "info", str(tmp_path / "gone.xacro")], capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 2
    assert_clean_error(proc.stderr, "gone.xacro")
    assert proc.stdout == ""


# ---- settings written for another algorithm, corrupted results ----------------------------------


def test_track_with_kabc_exits_1_for_missed_points_not_2_and_notes_that_f_and_cr_are_ignored(capsys, tmp_path):
    out_dir = tmp_path / "kabc"
    code, out, err = run(
        capsys,
        "track",
        EXAMPLES / "circular.yaml",
        "--algorithm",
        "kabc",
        "--points",
        2,
        "--out",
        out_dir,
        "--no-html",
        "--no-plots",
        "--no-progress",
    )
    assert code == 1, err  # KABC misses the 1e-4 m tolerance; the task's F and CR are not an error
    assert "Traceback" not in err
    notes = [line for line in err.splitlines() if line.startswith("note:")]
    assert len(notes) == 1, err
    words = set(notes[0].replace(",", " ").split())
    assert {"F", "CR", "'kabc'", "ignored"} <= words, notes[0]
    assert "missed the tolerance" in out
    summary = json.loads((out_dir / "summary.json").read_text())
    assert summary["algorithm"] == "kabc" and summary["completed"] == 2
    assert "F" not in summary["settings"] and "CR" not in summary["settings"]


@pytest.mark.parametrize("text", ['{"status": "complete", "points": 3, ', "{not json", "[1, 2, 3]", '"a string"'])
@pytest.mark.parametrize("html", [True, False])
def test_view_of_a_folder_with_a_corrupted_summary_exits_2_without_traceback(capsys, tmp_path, text, html):
    folder = tmp_path / "corrupt"
    folder.mkdir()
    (folder / "summary.json").write_text(text)
    (folder / "trajectory.csv").write_text("k\n")
    (folder / "metrics.csv").write_text("k\n")
    argv = ["view", folder] + (["--html", tmp_path / "a.html"] if html else [])
    code, _, err = run(capsys, *argv)
    assert code == 2
    assert_clean_error(err, "summary.json")
    assert not (tmp_path / "a.html").exists()


# ---- contradictory flags, corrupted and resumed folders -----------------------------------------


def test_track_with_resume_and_overwrite_exits_2_naming_both_flags_before_solving(capsys, tmp_path):
    out_dir = tmp_path / "both"
    code, out, err = run(
        capsys,
        "track",
        EXAMPLES / "circular.yaml",
        "--points",
        2,
        "--out",
        out_dir,
        "--resume",
        "--overwrite",
        "--no-html",
        "--no-plots",
        "--no-progress",
    )
    assert code == 2
    assert_clean_error(err, "--resume", "--overwrite")
    assert not out_dir.exists()


def _drop_last_metrics_row(folder: Path) -> None:
    lines = (folder / "metrics.csv").read_text().splitlines(keepends=True)
    (folder / "metrics.csv").write_text("".join(lines[:-1]))


def test_track_resume_after_metrics_lost_its_last_row_solves_it_again_and_says_one_point_was_dropped(capsys, tmp_path):
    out_dir = tmp_path / "circ"
    argv = [
        "track",
        coarse(EXAMPLES / "circular.yaml", tmp_path),
        "--points",
        3,
        "--out",
        out_dir,
        "--no-html",
        "--no-plots",
        "--no-progress",
    ]
    assert run(capsys, *argv)[0] == 0
    _drop_last_metrics_row(out_dir)
    code, out, err = run(capsys, *argv, "--resume")
    assert code == 0, err
    assert "Traceback" not in err
    notes = [line for line in err.splitlines() if "dropped" in line]
    assert len(notes) == 1, err
    assert "1 point" in notes[0] and "metrics.csv" in notes[0]
    summary = json.loads((out_dir / "summary.json").read_text())
    assert summary["status"] == "complete" and summary["completed"] == 3


def test_view_of_a_folder_with_a_truncated_row_writes_the_consistent_points_and_notes_file_and_line(capsys, tmp_path):
    out_dir = tmp_path / "circ"
    assert (
        run(
            capsys,
            "track",
            coarse(EXAMPLES / "circular.yaml", tmp_path),
            "--points",
            3,
            "--out",
            out_dir,
            "--no-html",
            "--no-plots",
            "--no-progress",
        )[0]
        == 0
    )
    trajectory = out_dir / "trajectory.csv"
    trajectory.write_text(trajectory.read_text().rstrip("\n")[:-5])
    html = tmp_path / "a.html"
    code, out, err = run(capsys, "view", out_dir, "--html", html)
    assert code == 0, err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and "Traceback" not in err, err
    assert "trajectory.csv line 4" in lines[0] and "dropped" in lines[0]
    assert html.is_file()


@pytest.mark.parametrize("command", ["info", "urdf"])
def test_cli_help_of_info_and_urdf_says_model_files_are_trusted_like_code(capsys, command):
    from coopik.cli import commands as cli

    with pytest.raises(SystemExit):
        cli.main([command, "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "trusted" in text and "Python" in text


def test_an_overwriting_run_without_plots_and_html_leaves_none_of_the_earlier_runs(capsys, tmp_path):
    out_dir = tmp_path / "circ"
    task = coarse(EXAMPLES / "circular.yaml", tmp_path)
    argv = ["track", task, "--points", 3, "--out", out_dir, "--no-progress", "--algorithm", "lm"]
    assert run(capsys, *argv)[0] == 0
    earlier = {"animation.html", "tracking_paths.png", "tracking_errors.png", "tracking_joints.png"}
    assert earlier <= {p.name for p in out_dir.iterdir()}
    code, _, err = run(capsys, *argv, "--overwrite", "--no-plots", "--no-html")
    assert code == 0, err
    assert not earlier & {p.name for p in out_dir.iterdir()}  # they described the run replaced
    assert err.count("left by an earlier run") == len(earlier)
