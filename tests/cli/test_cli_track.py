"""Tests of coopik.cli.track: the check, build, run and report steps of ``coopik track``."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest
from task_support import coarse
from tracking_support import hand_built

from coopik.cli import commands as cli
from coopik.cli import track as cli_track
from coopik.exceptions import InputError, TaskError

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "tasks"


def _args(task, **flags):
    """The parsed ``coopik track`` arguments of ``task`` with ``flags``."""
    argv = ["track", str(task)] + [f"--{k.replace('_', '-')}" if v is True else f"--{k}={v}" for k, v in flags.items()]
    return cli.build_parser().parse_args(argv)


def test_contradictory_flags_are_refused_before_the_task_file_is_read(tmp_path):
    with pytest.raises(InputError, match="--resume and --overwrite"):
        cli_track.check(_args(tmp_path / "never_written.yaml", resume=True, overwrite=True))


def test_check_resolves_the_task_with_its_overrides(tmp_path):
    job = cli_track.check(_args(EXAMPLES / "circular.yaml", points=4, seed=9, algorithm="lm", out=tmp_path / "o"))
    assert job.algorithm == "lm" and job.task.solver.seed == 9
    assert job.path.shape == (4, 3) and job.targets.shape == (4, 2, 3) and job.x0.shape == (16,)
    assert job.out == (tmp_path / "o").resolve()
    assert type(job.settings).__name__ == "LMSettings"  # the task's sde settings do not apply to lm


def test_an_unknown_algorithm_is_a_task_error_at_solver_algorithm(tmp_path):
    with pytest.raises(TaskError, match="solver.algorithm") as err:
        cli_track.check(_args(EXAMPLES / "circular.yaml", algorithm="simplex"))
    assert err.value.file is not None and err.value.file.endswith("circular.yaml")


def test_the_summary_table_lists_each_end_effector_and_the_counts():
    text = cli_track.summary_table(hand_built(4))
    lines = text.splitlines()
    assert lines[0].split() == ["end-effector", "RMS", "error", "[m]", "max", "error", "[m]"]
    assert lines[1].startswith("a ") and lines[2].startswith("b ")
    assert "points found: 2/4 (tolerance 0.0001 m)" in text and "answers by phase: local 4" in text


def test_the_summary_table_says_how_lm_and_hybrid_times_are_measured():
    result = hand_built(4)  # algorithm lm
    line = next(r for r in cli_track.summary_table(result).splitlines() if r.startswith("time per point"))
    assert "each point's cycles in the compiled loop, scaled to its call's wall time" in line
    result.algorithm = "sde"
    line = next(r for r in cli_track.summary_table(result).splitlines() if r.startswith("time per point"))
    assert line.startswith("time per point: median")


def test_report_says_whether_every_point_was_found_and_lists_those_that_were_not(capsys, tmp_path):
    args = SimpleNamespace(no_plots=True, no_html=True)
    job = SimpleNamespace(out=tmp_path)
    result = hand_built(4)  # points 1 and 3 not found
    result.errors[1] = 1.0  # [m]: point 1 missed the tolerance, point 3 met it outside the bounds
    assert cli_track.report(args, job, result, cli_track.Live()) is False
    out = capsys.readouterr().out
    assert "1 point(s) missed the tolerance 0.0001 m: 1\n" in out
    assert "1 point(s) met the tolerance but lie outside the joint bounds (strict_bounds): 3\n" in out
    result.found[:] = True
    assert cli_track.report(args, job, result, cli_track.Live()) is True


def test_a_model_of_primitives_is_tracked_and_exported_without_the_mesh_reader(tmp_path):
    probe = (
        "import sys; from coopik import cli; "
        f"code = cli.main(['track', {str(coarse(EXAMPLES / 'circular.yaml', tmp_path))!r}, '--points', '3', '--algorithm', 'lm', "
        f"'--out', {str(tmp_path / 'run')!r}, '--no-progress', '--no-plots']); "
        "print(code, 'trimesh' in sys.modules)"
    )
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True)
    assert done.stdout.split()[-2:] == ["0", "False"], done.stderr
    assert (tmp_path / "run" / "animation.html").is_file()


def test_only_a_model_with_mesh_files_needs_the_mesh_reader():
    with_meshes = SimpleNamespace(source=SimpleNamespace(xml='<robot><link><visual><geometry><mesh filename="a.stl"/>'))
    primitives = SimpleNamespace(source=SimpleNamespace(xml="<robot><link><visual><geometry><meshes_of_nothing/>"))
    assert cli_track._has_meshes(with_meshes) and not cli_track._has_meshes(primitives)
    assert not cli_track._has_meshes(SimpleNamespace(source=None))


def test_the_largest_joint_step_is_between_consecutive_points_and_the_move_from_x0_is_apart():
    result = hand_built(4)
    result.x[:] = [[0.0, 0.0], [0.1, -0.3], [0.2, -0.2], [0.25, -0.2]]  # steps 0.3, 0.1, 0.05
    result.max_step[:] = [5.0, 0.3, 0.1, 0.05]  # the first is the move from a far x0
    text = cli_track.summary_table(result)
    assert "largest joint step between points 0.3000 (from x0 to point 0: 5.0000)" in text


def test_a_run_with_collision_avoidance_on_a_model_without_geometry_says_nothing_is_checked(capsys, tmp_path):
    text = (EXAMPLES / "planar_bases.yaml").read_text().replace("../models/", f"{EXAMPLES.parent}/models/")
    text = text.replace(
        "  path: {type: circular, points: 200}\n",
        "  path: {type: circular, points: 3}\n  collision: true\n  max_step: false\n",
    )
    task = tmp_path / "task.yaml"
    task.write_text(text)
    code = cli.main(["track", str(task), "--out", str(tmp_path / "run"), "--no-progress", "--no-plots", "--no-html"])
    out, err = capsys.readouterr()
    assert code == 0, err
    assert "clearance: no collision geometry (or every pair disabled): nothing checked" in out
    assert "least inf" not in out
    note = f"coopik track: note: {task}: collision avoidance asked for, but the robot has no collision geometry"
    assert err.strip().startswith(note) and "Warning" not in err, err


@pytest.mark.parametrize("quiet", [False, True])
def test_track_shows_the_html_progress_line_unless_no_progress(quiet, tmp_path, capsys):
    argv = ["track", str(EXAMPLES / "precise_circle.yaml"), "--points", "20"]  # small steps: no jump
    argv += ["--out", str(tmp_path / "run"), "--no-plots", *(["--no-progress"] if quiet else [])]
    assert cli.main(argv) == 0
    err = capsys.readouterr().err
    assert ("writing animation.html" in err) is not quiet
    assert (tmp_path / "run" / "animation.html").is_file()
