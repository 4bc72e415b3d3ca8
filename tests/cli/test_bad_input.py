"""Bad input of every kind: exit 2 (or 1 where points missed), one line naming the culprit, nothing lost.

Each case runs ``coopik.cli.commands.main`` in this process (capsys), except the signal tests, which need
a real process. Every case checks the exit status, that stderr holds no traceback, that the
message names the field or file at fault, and, where a results folder is involved, that the
rows saved in it are byte for byte the same after the failed call.

Grow this file: a bad input that slips through as a traceback, a wrong exit status or a lost
point belongs here as one more row of a table below.
"""

from __future__ import annotations

import json
import re
import resource
import shutil
import signal
import socket
import stat
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
from task_support import alias_bomb

import coopik
from coopik import paths
from coopik._core import memory
from coopik.cli import commands as cli
from coopik.exceptions import InputError, SettingsError
from coopik.model.robot import youbots_xacro_path
from coopik.optimizers import SDESettings, minimize
from coopik.optimizers import base as optimizers_base

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "tasks"

BASE = """\
robot:
  model: youbots
task:
  relative: [[0.0, -0.5, 0.0]]
  initial: neutral
  path: {type: circular, points: 4}
"""
RUN_FILES = ("trajectory.csv", "metrics.csv", "summary.json")
QUIET = ("--no-html", "--no-plots", "--no-progress")


def run(capsys, *argv) -> tuple[int, str, str]:
    """``coopik ARGV`` in this process: (exit status, stdout, stderr); argparse errors count as exits."""
    try:
        code = cli.main([str(a) for a in argv])
    except SystemExit as exc:
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


def check(code: int, err: str, expected: int, *fragments: str) -> None:
    """The exit status, no traceback and the fragments naming what is wrong (all in stderr)."""
    assert code == expected, err
    assert "Traceback" not in err, err
    assert err.strip(), "no message at all"
    for fragment in fragments:
        assert fragment in err, f"{fragment!r} not in: {err}"


def write(folder: Path, text: str, name: str = "task.yaml") -> Path:
    file = folder / name
    file.write_text(textwrap.dedent(text))
    return file


def snapshot(folder: Path) -> dict[str, bytes]:
    """The saved run's files, to compare before and after a call that must not touch them."""
    return {name: (folder / name).read_bytes() for name in RUN_FILES if (folder / name).is_file()}


# ---- the task file: YAML and schema ----------------------------------------------------------------

# (id, the task file's text, fragments the message must hold); each exits 2 before any robot is built
YAML_CASES = [
    (
        "syntax-unclosed-list",
        BASE.replace("[[0.0, -0.5, 0.0]]", "[[0.0, -0.5, 0.0]"),
        ["task.yaml", "YAML syntax error", "line"],
    ),
    ("syntax-tab-indent", BASE.replace("  model: youbots", "\tmodel: youbots"), ["task.yaml", "YAML syntax error"]),
    ("syntax-bad-mapping", "robot: {model: youbots\ntask: ]\n", ["task.yaml", "YAML syntax error"]),
    ("empty-file", "", ["task.yaml", "empty"]),
    ("only-a-comment", "# nothing here\n", ["task.yaml", "empty"]),
    ("list-at-top-level", "- robot\n- task\n", ["task.yaml", "top level must be a mapping", "list"]),
    ("scalar-at-top-level", "hello\n", ["task.yaml", "top level must be a mapping"]),
    ("duplicate-top-key", BASE + "robot:\n  model: youbots\n", ["task.yaml", "'robot' appears twice"]),
    (
        "duplicate-nested-key",
        BASE.replace("  model: youbots", "  model: youbots\n  model: youbots"),
        ["line 3", "'model' appears twice"],
    ),
    ("unknown-top-key", BASE + "robots: {}\n", ["robots", "allowed keys"]),
    (
        "unknown-nested-key",
        BASE.replace("points: 4}", "points: 4, radious: 0.1}"),
        ["task.path.radious", "allowed keys"],
    ),
    ("unknown-solver-key", BASE + "solver: {algo: sde}\n", ["solver.algo"]),
    ("missing-robot", BASE.replace("robot:\n  model: youbots\n", ""), ["robot", "missing"]),
    ("missing-path", BASE.replace("  path: {type: circular, points: 4}\n", ""), ["task.path", "missing"]),
    ("unknown-path-type", BASE.replace("circular", "spiral"), ["task.path.type", "spiral", "sinusoidal"]),
    ("string-for-points", BASE.replace("points: 4", "points: many"), ["task.path.points", "line 6"]),
    ("quoted-number-for-points", BASE.replace("points: 4", 'points: "4"'), ["task.path.points"]),
    ("float-for-points", BASE.replace("points: 4", "points: 4.0"), ["task.path.points"]),
    ("bool-for-points", BASE.replace("points: 4", "points: true"), ["task.path.points"]),
    ("quoted-number-for-radius", BASE.replace("points: 4}", 'points: 4, radius: "0.2"}'), ["task.path.radius"]),
    ("bool-for-z", BASE.replace("points: 4}", "points: 4, z: true}"), ["task.path.z"]),
    ("nan-for-z", BASE.replace("points: 4}", "points: 4, z: .nan}"), ["task.path.z", "finite"]),
    ("inf-for-radius", BASE.replace("points: 4}", "points: 4, radius: .inf}"), ["task.path.radius"]),
    ("negative-radius", BASE.replace("points: 4}", "points: 4, radius: -0.2}"), ["task.path.radius"]),
    ("nan-in-relative", BASE.replace("[[0.0, -0.5, 0.0]]", "[[.nan, -0.5, 0.0]]"), ["task.relative[0][0]"]),
    ("two-numbers-relative", BASE.replace("[[0.0, -0.5, 0.0]]", "[[0.0, -0.5]]"), ["task.relative[0]", "at least 3"]),
    ("negative-points", BASE.replace("points: 4", "points: -5"), ["task.path.points", "greater than or equal to 2"]),
    ("zero-points", BASE.replace("points: 4", "points: 0"), ["task.path.points"]),
    ("one-point", BASE.replace("points: 4", "points: 1"), ["task.path.points"]),
    ("negative-seed", BASE + "solver: {seed: -1}\n", ["solver.seed"]),
    ("string-seed", BASE + "solver: {seed: one}\n", ["solver.seed"]),
    ("initial-unknown-word", BASE.replace("initial: neutral", "initial: home"), ["task.initial", "home"]),
    ("initial-nan-item", BASE.replace("initial: neutral", "initial: [0.0, .nan]"), ["task.initial[1]", "finite"]),
    ("initial-bool-item", BASE.replace("initial: neutral", "initial: {mm1_base_x: true}"), ["task.initial.mm1_base_x"]),
    (
        "waypoints-one-point",
        BASE.replace("{type: circular, points: 4}", "{type: waypoints, waypoints: [[0.5, 0, 0.3]]}"),
        ["task.path.waypoints", "at least 2"],
    ),
    (
        "csv-file-missing",
        BASE.replace("{type: circular, points: 4}", "{type: csv, file: gone.csv}"),
        ["task.path.file", "gone.csv"],
    ),
    (
        "model-file-missing",
        BASE.replace("model: youbots", "model: gone.urdf\n  end_effectors: [tool]"),
        ["robot.model", "gone.urdf"],
    ),
    ("end-effectors-missing", BASE.replace("model: youbots", "model: tiago_dual"), ["robot.end_effectors", "required"]),
    ("xacro-args-list", BASE.replace("model: youbots", "model: youbots\n  xacro_args: [a, b]"), ["robot.xacro_args"]),
    ("nested-3000-deep", BASE.replace("[[0.0, -0.5, 0.0]]", "[" * 3000 + "]" * 3000), ["task.yaml", "MAX_DEPTH"]),
    # absurd sizes: refused with the limit named, before anything is allocated
    ("points-1e12", BASE.replace("points: 4", "points: 1000000000000"), ["task.path.points", f"{paths.MAX_POINTS}"]),
    (
        "points-over-2**63",
        BASE.replace("points: 4", f"points: {2**63 + 7}"),
        ["task.path.points", f"{paths.MAX_POINTS}"],
    ),
    ("points-10**100", BASE.replace("points: 4", f"points: {10**100}"), ["task.path.points", f"{paths.MAX_POINTS}"]),
    (
        "waypoints-resampled-1e12",
        BASE.replace(
            "{type: circular, points: 4}",
            "{type: waypoints, waypoints: [[0.5, 0, 0.3], [0.6, 0, 0.3]], points: 1000000000000}",
        ),
        ["task.path.points", f"{paths.MAX_POINTS}"],
    ),
]


@pytest.mark.parametrize("text, fragments", [c[1:] for c in YAML_CASES], ids=[c[0] for c in YAML_CASES])
def test_a_bad_task_file_exits_2_naming_the_file_and_field(capsys, tmp_path, text, fragments):
    task = write(tmp_path, text)
    out_dir = tmp_path / "out"
    code, _, err = run(capsys, "track", task, "--out", out_dir, *QUIET)
    check(code, err, 2, *fragments)
    assert len([line for line in err.splitlines() if line.strip()]) == 1 or "problems" in err, err
    assert not out_dir.exists()  # refused before the results folder was made


def test_a_yaml_alias_bomb_in_task_relative_exits_2_at_once_in_process(capsys, tmp_path):
    task = write(tmp_path, alias_bomb())
    start = time.perf_counter()
    code, _, err = run(capsys, "track", task, "--out", tmp_path / "out", *QUIET)
    assert time.perf_counter() - start < 2.0
    check(code, err, 2, "task.yaml", "MAX_ALIAS_NODES")
    assert len(err) < 500, err


@pytest.mark.slow
def test_a_yaml_alias_bomb_exits_2_as_fast_as_any_bad_task_file(tmp_path):
    # what the bomb may add to the child's start-up (its imports) is < 2 s of CPU; CPU, not wall
    # time, as a loaded machine can hold either child back for seconds
    def elapsed(text: str) -> tuple[float, subprocess.CompletedProcess]:
        argv = [sys.executable, "-m", "coopik", "track", str(write(tmp_path, text)), "--out", str(tmp_path / "o")]
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        done = subprocess.run(argv, capture_output=True, text=True, timeout=120)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime), done

    baseline, plain = elapsed(BASE + "robots: {}\n")
    bombed, done = elapsed(alias_bomb())
    assert (plain.returncode, done.returncode) == (2, 2), done.stderr
    assert "Traceback" not in done.stderr and "MAX_ALIAS_NODES" in done.stderr, done.stderr
    assert bombed < baseline + 2.0, (bombed, baseline)


def test_a_task_file_that_is_not_text_exits_2_naming_it(capsys, tmp_path):
    task = tmp_path / "binary.yaml"
    task.write_bytes(b"\xff\xfe\x00robot\x00")
    check(*run(capsys, "track", task, *QUIET)[::2], 2, "binary.yaml", "cannot read")


# the errors that need the robot: relative count, initial values, frames, bounds, solver settings
ROBOT_CASES = [
    (
        "relative-count",
        BASE.replace("[[0.0, -0.5, 0.0]]", "[[0.0, -0.5, 0.0], [0.0, 0.5, 0.0]]"),
        ["task.relative", "expected 1"],
    ),
    (
        "initial-unknown-joint",
        BASE.replace("initial: neutral", "initial: {elbow: 0.1}"),
        ["task.initial.elbow", "mm1_base_x"],
    ),
    ("initial-wrong-length", BASE.replace("initial: neutral", "initial: [0.0, 0.0]"), ["task.initial", "expected 16"]),
    (
        "initial-outside-bounds",
        BASE.replace("initial: neutral", "initial: {mm1_arm_joint_1: 50.0}"),
        ["task.initial.mm1_arm_joint_1", "outside its bounds"],
    ),
    (
        "unknown-end-effector",
        BASE.replace("model: youbots", "model: youbots\n  end_effectors: [mm1_tool, hand]"),
        ["robot.end_effectors", "hand"],
    ),
    (
        "bounds-unknown-joint",
        BASE.replace("model: youbots", "model: youbots\n  bounds: {knee: [0, 1]}"),
        ["robot.bounds", "knee"],
    ),
    (
        "unknown-xacro-arg",
        BASE.replace("model: youbots", "model: youbots\n  xacro_args: {nope: 1}"),
        ["robot.model", "nope"],
    ),
    ("unknown-algorithm", BASE + "solver: {algorithm: simplex}\n", ["solver.algorithm", "simplex", "hybrid"]),
    ("unknown-setting", BASE + "solver: {settings: {restartz: 3}}\n", ["solver.settings", "restartz"]),
    ("negative-restarts", BASE + "solver: {settings: {restarts: -1}}\n", ["solver.settings", "restarts"]),
    ("unknown-objective", BASE + "solver: {objective: {gamma: 1}}\n", ["solver.objective", "gamma"]),
    ("negative-tolerance", BASE + "solver: {objective: {tolerance: -1.0}}\n", ["solver.objective", "tolerance"]),
    (
        "population-1e9",
        BASE + "solver: {algorithm: sde, settings: {population: 1000000000}}\n",
        ["solver.settings", "population", f"{optimizers_base.MAX_POPULATION}"],
    ),
    (
        "population-over-2**63",
        BASE + f"solver: {{algorithm: sde, settings: {{population: {2**63 + 1}}}}}\n",
        ["solver.settings", "population", f"{optimizers_base.MAX_POPULATION}"],
    ),
    (
        "global-population-1e9",
        BASE + "solver: {settings: {global_settings: {population: 1000000000}}}\n",
        ["solver.settings", "population", f"{optimizers_base.MAX_POPULATION}"],
    ),
    (
        "max-generations-1e15",
        BASE + "solver: {algorithm: de, settings: {max_generations: 1000000000000000}}\n",
        ["solver.settings", "max_generations", f"{optimizers_base.MAX_GENERATIONS}"],
    ),
]


@pytest.mark.parametrize("text, fragments", [c[1:] for c in ROBOT_CASES], ids=[c[0] for c in ROBOT_CASES])
def test_a_task_wrong_for_its_robot_or_solver_exits_2_naming_the_field(capsys, tmp_path, text, fragments):
    task = write(tmp_path, text)
    out_dir = tmp_path / "out"
    code, _, err = run(capsys, "track", task, "--out", out_dir, *QUIET)
    check(code, err, 2, "task.yaml", *fragments)
    assert not any((out_dir / name).exists() for name in RUN_FILES)


# ---- sizes through the Python API ---------------------------------------------------------------------


@pytest.mark.parametrize(
    "make",
    [
        lambda m: paths.circular(m),
        lambda m: paths.sinusoidal(m),
        lambda m: paths.trapezoidal(m),
        lambda m: paths.rose(m),
        lambda m: paths.waypoints([[0.5, 0, 0.3], [0.6, 0, 0.3]], m),
    ],
    ids=["circular", "sinusoidal", "trapezoidal", "rose", "waypoints"],
)
@pytest.mark.parametrize("m", [10**12, 2**63 + 1, np.int64(2**62)], ids=["1e12", "2**63+1", "int64"])
def test_a_path_of_absurd_size_is_an_input_error_naming_points_and_the_cap(make, m):
    with pytest.raises(InputError, match=rf"(points|samples) must be at most {paths.MAX_POINTS}"):
        make(m)


def test_the_cap_itself_is_accepted_and_one_more_is_not():
    assert paths.circular(paths.MAX_POINTS).shape == (paths.MAX_POINTS, 3)
    with pytest.raises(InputError, match="MAX_POINTS"):
        paths.circular(paths.MAX_POINTS + 1)


def test_a_csv_path_longer_than_the_cap_is_refused_naming_the_file_and_line(tmp_path, monkeypatch):
    monkeypatch.setattr(paths.sampling, "MAX_POINTS", 5)  # the cap every path type reads
    file = tmp_path / "long.csv"
    file.write_text("x,y,z\n" + "".join(f"0.5,{i / 100},0.3\n" for i in range(8)))
    with pytest.raises(InputError, match=r"long\.csv, line 7: .*more than 5 points"):
        paths.from_csv(file)


@pytest.mark.parametrize(
    "field, value, cap",
    [
        ("population", 10**9, "MAX_POPULATION"),
        ("population", 2**63 + 1, "MAX_POPULATION"),
        ("max_generations", 10**15, "MAX_GENERATIONS"),
    ],
)
def test_absurd_optimizer_sizes_are_settings_errors_naming_field_and_cap(field, value, cap):
    with pytest.raises(SettingsError, match=rf"'{field}' must be at most {getattr(optimizers_base, cap)}"):
        SDESettings(**{field: value})


def test_a_population_that_does_not_fit_in_memory_is_refused_before_it_is_drawn(monkeypatch):
    monkeypatch.setattr(memory, "available_memory", lambda: 50 * 2**20)  # 50 MiB
    bounds = (-np.ones(1000), np.ones(1000))
    with pytest.raises(SettingsError, match=r"'population'.*1000 variables.*MiB.*available"):
        minimize(lambda X: (X**2).sum(1), bounds, algorithm="sde", settings=SDESettings(population=100_000), rng=0)


def test_a_run_that_does_not_fit_in_memory_is_a_task_error_naming_points(capsys, tmp_path, monkeypatch):
    monkeypatch.setattr(memory, "available_memory", lambda: 20 * 2**20)  # 20 MiB
    task = write(tmp_path, BASE.replace("points: 4", "points: 900000"))
    code, _, err = run(capsys, "track", task, "--out", tmp_path / "out", *QUIET)
    check(code, err, 2, "task.yaml", "task.path.points", "900000", "available")
    assert not (tmp_path / "out").exists()


# ---- models: URDF and xacro -----------------------------------------------------------------------------


@pytest.fixture(scope="module")
def youbots_urdf(tmp_path_factory) -> Path:
    file = tmp_path_factory.mktemp("model") / "pair.urdf"
    assert cli.main(["urdf", str(youbots_xacro_path()), "-o", str(file)]) == 0
    return file


def _model(kind: str, folder: Path, urdf: Path) -> Path:
    file = (
        folder
        / {"not-xml": "hello.urdf", "truncated": "half.urdf", "not-urdf": "svg.urdf", "bad-xacro": "bad.xacro"}[kind]
    )
    text = urdf.read_text()
    file.write_text(
        {
            "not-xml": "hello, I am no robot\n",
            "truncated": text[: len(text) // 2],
            "not-urdf": '<svg xmlns="http://www.w3.org/2000/svg"/>',
            "bad-xacro": '<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="r"><link name="${nope}"/></robot>',
        }[kind]
    )
    return file


@pytest.mark.parametrize("kind", ["not-xml", "truncated", "not-urdf", "bad-xacro"])
@pytest.mark.parametrize("how", ["info", "task"])
def test_a_broken_model_file_exits_2_naming_the_file(capsys, tmp_path, youbots_urdf, kind, how):
    model = _model(kind, tmp_path, youbots_urdf)
    if how == "info":
        code, _, err = run(capsys, "info", model, "--end-effectors", "mm1_tool")
    else:
        task = write(
            tmp_path, BASE.replace("model: youbots", f"model: {model.name}\n  end_effectors: [mm1_tool, mm2_tool]")
        )
        code, _, err = run(capsys, "track", task, "--out", tmp_path / "out", *QUIET)
        assert "robot.model" in err
    check(code, err, 2, model.name)


MODEL_CLI_CASES = [
    ("missing-file", ["info", "{tmp}/gone.urdf"], ["gone.urdf"]),
    ("missing-xacro", ["urdf", "{tmp}/gone.xacro", "-o", "{tmp}/o.urdf"], ["gone.xacro"]),
    ("unknown-frame", ["info", "{urdf}", "--end-effectors", "mm1_tool", "claw"], ["claw"]),
    ("unknown-xacro-arg", ["info", "{xacro}", "--xacro-arg", "nope=1"], ["nope"]),
    ("xacro-arg-without-value", ["info", "{xacro}", "--xacro-arg", "nope"], ["--xacro-arg", "NAME=VALUE"]),
    ("urdf-output-in-missing-folder", ["urdf", "{xacro}", "-o", "{tmp}/no/such/o.urdf"], ["o.urdf"]),
    ("urdf-output-is-a-folder", ["urdf", "{xacro}", "-o", "{tmp}"], ["cannot write"]),
    ("model-folder", ["info", "{tmp}", "--end-effectors", "tool"], [""]),
]


@pytest.mark.parametrize("argv, fragments", [c[1:] for c in MODEL_CLI_CASES], ids=[c[0] for c in MODEL_CLI_CASES])
def test_model_commands_with_bad_input_exit_2_naming_the_culprit(capsys, tmp_path, youbots_urdf, argv, fragments):
    values = {"tmp": tmp_path, "urdf": youbots_urdf, "xacro": youbots_xacro_path()}
    code, _, err = run(capsys, *[a.format(**values) for a in argv])
    check(code, err, 2, *fragments)


# ---- the command line ---------------------------------------------------------------------------------

CLI_CASES = [
    ("unknown-algorithm", ["--algorithm", "simplex"], ["simplex", "hybrid", "sde"]),
    ("seed-not-a-number", ["--seed", "abc"], ["--seed", "abc"]),
    ("seed-negative", ["--seed", "-1"], ["solver.seed", "command-line override"]),
    ("seed-float", ["--seed", "1.5"], ["--seed"]),
    ("points-zero", ["--points", "0"], ["task.path.points", "command-line override"]),
    ("points-negative", ["--points", "-1"], ["task.path.points"]),
    ("points-1e14", ["--points", "1e14"], ["--points", "1e14"]),
    ("points-huge", ["--points", "1000000000000"], ["task.path.points", f"{paths.MAX_POINTS}"]),
    ("points-over-2**64", ["--points", str(2**64 + 1)], ["task.path.points", f"{paths.MAX_POINTS}"]),
    ("resume-and-overwrite", ["--resume", "--overwrite"], ["--resume", "--overwrite"]),
    ("unknown-flag", ["--fast"], ["--fast"]),
]


@pytest.mark.parametrize("extra, fragments", [c[1:] for c in CLI_CASES], ids=[c[0] for c in CLI_CASES])
def test_bad_track_arguments_exit_2_naming_the_flag_or_field(capsys, tmp_path, extra, fragments):
    out_dir = tmp_path / "out"
    code, _, err = run(capsys, "track", EXAMPLES / "precise_circle.yaml", "--out", out_dir, *QUIET, *extra)
    check(code, err, 2, *fragments)
    assert not out_dir.exists()


@pytest.mark.parametrize(
    "argv, fragments",
    [
        (["track", "{tmp}/none.yaml"], ["none.yaml", "not found"]),
        (["track", "{tmp}"], ["it is a folder"]),
        (["track"], ["task"]),
        (["teleport"], ["teleport"]),
        (["view"], ["results"]),
        (["info", "{tmp}/task.yml"], ["task.yml"]),
    ],
)
def test_missing_or_wrong_files_and_commands_exit_2(capsys, tmp_path, argv, fragments):
    code, _, err = run(capsys, *[a.format(tmp=tmp_path) for a in argv])
    check(code, err, 2, *fragments)


STUDY = ["study", "--paths", "rose", "--algorithms", "sde", "--runs", "0", "--points", "3", "--no-progress"]


@pytest.mark.parametrize(
    "extra, fragments",
    [
        (["--scheduler", "foo:bar:baz"], ["scheduler 'foo:bar:baz'", "tcp://HOST:PORT"]),
        (["--scheduler", "http://127.0.0.1:8787"], ["unknown scheme 'http'", "dashboard"]),
        (["--workers", "0"], ["workers must be an integer >= 1", "got 0"]),
        (["--workers", "-1"], ["workers must be an integer >= 1", "got -1"]),
        (["--workers", "1.7"], ["--workers", "1.7"]),
        (["--runs", "100000000"], ["coopik.study.jobs.MAX_JOBS"]),
        (["--points", "1000000000000"], ["points must be at most 1000000 (coopik.paths.MAX_POINTS)"]),
    ],
    ids=[
        "malformed-scheduler",
        "http-scheduler",
        "workers-0",
        "workers-negative",
        "workers-float",
        "runs-1e8",
        "points-1e12",
    ],
)
def test_bad_study_arguments_exit_2_naming_the_flag(capsys, tmp_path, extra, fragments):
    code, _, err = run(capsys, *STUDY, "--out", tmp_path / "s", *extra)
    check(code, err, 2, *fragments)
    assert not (tmp_path / "s").exists()


@pytest.mark.slow
def test_an_unreachable_scheduler_exits_2_in_one_line_within_the_connect_timeout(tmp_path):
    from coopik.study.engine import CONNECT_TIMEOUT

    with socket.socket() as s:  # a loopback port nothing listens on
        s.bind(("127.0.0.1", 0))
        address = f"tcp://127.0.0.1:{s.getsockname()[1]}"
    argv = [sys.executable, "-m", "coopik", *STUDY, "--out", str(tmp_path / "s"), "--scheduler", address]
    start = time.perf_counter()
    done = subprocess.run(argv, capture_output=True, text=True, timeout=120)
    assert time.perf_counter() - start < CONNECT_TIMEOUT + 30  # the imports and the plan take the rest
    assert done.returncode == 2, done.stderr
    # nothing after the message: no Dask client left to print its own traceback at exit
    assert "Traceback" not in done.stderr and "Exception ignored" not in done.stderr, done.stderr
    lines = [line for line in done.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and address in lines[0] and f"within {CONNECT_TIMEOUT:.0f} s" in lines[0], done.stderr


# ---- resume: a saved run is never lost or mixed -------------------------------------------------------


@pytest.fixture(scope="module")
def saved_run(tmp_path_factory) -> tuple[Path, Path]:
    """A task and a complete 4-point run of it (copy the folder before changing anything).

    Four points a quarter-circle apart are steps larger than the default allowed step, so the
    task judges no continuity: the run is complete and exits 0.
    """
    folder = tmp_path_factory.mktemp("saved")
    task = write(folder, BASE + "  max_step: false\n")
    out = folder / "run"
    assert cli.main(["track", str(task), "--out", str(out), *QUIET]) == 0
    return task, out


def _copy_run(saved_run, tmp_path) -> tuple[Path, Path]:
    task, out = saved_run
    copy = tmp_path / "run"
    shutil.copytree(out, copy)
    return task, copy


RESUME_CASES = [
    ("changed-seed", lambda t: t, ["--resume", "--seed", "9"], ["seed", "0", "9"]),
    ("changed-algorithm", lambda t: t, ["--resume", "--algorithm", "lm"], ["algorithm", "hybrid", "lm"]),
    ("changed-points", lambda t: t, ["--resume", "--points", "5"], ["its path differs"]),
    (
        "changed-radius",
        lambda t: t.replace("points: 4}", "points: 4, radius: 0.15}"),
        ["--resume"],
        ["its path differs"],
    ),
    ("changed-path-type", lambda t: t.replace("circular", "rose"), ["--resume"], ["its path differs"]),
    ("changed-relative", lambda t: t.replace("-0.5", "-0.45"), ["--resume"], ["its relative differs"]),
    (
        "changed-initial",
        lambda t: t.replace("initial: neutral", "initial: {mm2_base_y: -0.5}"),
        ["--resume"],
        ["its x0 differs"],
    ),
    (
        "changed-bounds",
        lambda t: t.replace("model: youbots", "model: youbots\n  bounds: {mm1_base_x: [-1.0, 1.0]}"),
        ["--resume"],
        ["robot model changed", "bounds"],
    ),
    ("changed-settings", lambda t: t + "solver: {settings: {restarts: 3}}\n", ["--resume"], ["settings"]),
    ("neither-resume-nor-overwrite", lambda t: t, [], ["holds a saved run already", "--resume", "--overwrite"]),
]


@pytest.mark.parametrize("edit, extra, fragments", [c[1:] for c in RESUME_CASES], ids=[c[0] for c in RESUME_CASES])
def test_a_resume_that_does_not_match_the_saved_run_exits_2_and_keeps_every_saved_row(
    capsys, tmp_path, saved_run, edit, extra, fragments
):
    task, out = _copy_run(saved_run, tmp_path)
    changed = write(tmp_path, edit(task.read_text()), "changed.yaml")
    before = snapshot(out)
    code, _, err = run(capsys, "track", changed, "--out", out, *QUIET, *extra)
    check(code, err, 2, str(out.name), *fragments)
    assert snapshot(out) == before


@pytest.mark.parametrize(
    "files, fragments",
    [
        ({"summary.json": '{"hello": "world"}'}, ["summary.json", "not a valid coopik summary"]),
        ({"summary.json": "{torn"}, ["summary.json"]),
        ({"trajectory.csv": "t,x\n0,1\n"}, ["no summary.json", "--overwrite"]),
        ({"metrics.csv": "whatever\n", "notes.txt": "mine"}, ["no summary.json"]),
    ],
)
def test_resume_into_a_foreign_folder_exits_2_and_leaves_its_files_alone(capsys, tmp_path, files, fragments):
    folder = tmp_path / "foreign"
    folder.mkdir()
    for name, text in files.items():
        (folder / name).write_text(text)
    code, _, err = run(capsys, "track", write(tmp_path, BASE), "--out", folder, "--resume", *QUIET)
    check(code, err, 2, "foreign", *fragments)
    assert {p.name: p.read_text() for p in folder.iterdir() if p.name in files} == files


# ---- view --------------------------------------------------------------------------------------------


def _corrupt(kind: str, folder: Path) -> None:
    if kind == "summary-garbage":
        (folder / "summary.json").write_text("\x00\x01garbage")
    elif kind == "summary-missing-keys":
        (folder / "summary.json").write_text('{"status": "complete"}')
    elif kind == "metrics-header":
        lines = (folder / "metrics.csv").read_text().splitlines(keepends=True)
        (folder / "metrics.csv").write_text("k,a,b\n" + "".join(lines[1:]))
    elif kind == "trajectory-gone":
        (folder / "trajectory.csv").unlink()
    elif kind == "summary-is-a-folder":
        (folder / "summary.json").unlink()
        (folder / "summary.json").mkdir()


@pytest.mark.parametrize(
    "kind, fragments",
    [
        ("summary-garbage", ["summary.json"]),
        ("summary-missing-keys", ["summary.json"]),
        ("metrics-header", ["metrics.csv", "header"]),
        ("trajectory-gone", ["trajectory.csv"]),
        ("summary-is-a-folder", ["not a coopik results folder"]),
    ],
)
def test_view_of_a_corrupted_results_folder_exits_2_naming_the_file(capsys, tmp_path, saved_run, kind, fragments):
    _, out = _copy_run(saved_run, tmp_path)
    _corrupt(kind, out)
    html = tmp_path / "a.html"
    code, _, err = run(capsys, "view", out, "--html", html)
    check(code, err, 2, *fragments)
    assert not html.exists()


@pytest.mark.parametrize(
    "target, fragments",
    [
        ("{tmp}/gone", ["gone", "summary.json"]),
        ("{tmp}", ["not a coopik results folder"]),
        ("{tmp}/file.txt", ["file.txt"]),
    ],
)
def test_view_of_a_missing_or_foreign_folder_exits_2_naming_it(capsys, tmp_path, target, fragments):
    (tmp_path / "file.txt").write_text("hello")
    code, _, err = run(capsys, "view", target.format(tmp=tmp_path), "--html", tmp_path / "a.html")
    check(code, err, 2, *fragments)


# ---- solvable, but not well: exit 1, or refused before solving -------------------------------------------


def test_points_that_miss_the_tolerance_exit_1_listing_them_without_a_traceback(capsys, tmp_path):
    starved = (
        BASE.replace("points: 4", "points: 2")
        + "solver: {algorithm: sde, settings: {population: 5, max_generations: 1}}\n"
    )
    out = tmp_path / "out"
    code, stdout, err = run(capsys, "track", write(tmp_path, starved), "--out", out, *QUIET)
    assert code == 1 and "Traceback" not in err, err
    assert "missed the tolerance" in stdout
    assert coopik.TrackingResult.load(out).completed == 2  # kept, and listed


def test_a_target_out_of_reach_exits_2_naming_the_point_before_the_folder_is_made(capsys, tmp_path):
    far = BASE.replace("points: 4}", "points: 4, center: [50.0, 0.0]}")
    out = tmp_path / "out"
    code, _, err = run(capsys, "track", write(tmp_path, far), "--out", out, *QUIET)
    check(code, err, 2, "task.yaml", "path point 0")
    assert not out.exists()


# ---- faults: the file system says no ------------------------------------------------------------------


def _chmod_bites(folder: Path) -> bool:
    try:
        (folder / "probe").write_text("")
    except OSError:
        return True
    (folder / "probe").unlink()
    return False


def test_an_unwritable_output_folder_exits_2_naming_it(capsys, tmp_path):
    parent = tmp_path / "locked"
    parent.mkdir()
    parent.chmod(stat.S_IRUSR | stat.S_IXUSR)
    try:
        if not _chmod_bites(parent):
            pytest.skip("running as root: chmod does not stop this process writing (see the /proc case)")
        code, _, err = run(capsys, "track", write(tmp_path, BASE), "--out", parent / "run", *QUIET)
        check(code, err, 2, "locked")
    finally:
        parent.chmod(stat.S_IRWXU)


@pytest.mark.skipif(not Path("/proc/self").is_dir(), reason="needs Linux /proc")
def test_an_output_folder_on_a_file_system_nobody_can_write_exits_2_naming_it(capsys, tmp_path):
    code, _, err = run(capsys, "track", write(tmp_path, BASE), "--out", "/proc/coopik-results", *QUIET)
    check(code, err, 2, "/proc/coopik-results")


def test_resume_in_a_folder_made_read_only_exits_2_and_keeps_every_saved_row(capsys, tmp_path, saved_run):
    task, out = _copy_run(saved_run, tmp_path)
    before = snapshot(out)
    out.chmod(stat.S_IRUSR | stat.S_IXUSR)
    try:
        if not _chmod_bites(out):
            pytest.skip("running as root: chmod does not stop this process writing")
        code, _, err = run(capsys, "track", task, "--out", out, "--resume", "--points", "6", *QUIET)
        check(code, err, 2, out.name)
    finally:
        out.chmod(stat.S_IRWXU)
    assert snapshot(out) == before


@pytest.mark.parametrize("where", ["file", "below-a-file"])
def test_a_results_folder_that_is_a_file_exits_2_and_leaves_the_file_alone(capsys, tmp_path, where):
    file = tmp_path / "results"
    file.write_text("my notes\n")
    out = file if where == "file" else file / "run"
    code, _, err = run(capsys, "track", write(tmp_path, BASE), "--out", out, *QUIET)
    check(code, err, 2, "results")
    assert file.read_text() == "my notes\n"


def test_a_ctrl_c_during_the_first_checkpoint_leaves_a_folder_the_next_run_can_use(capsys, tmp_path, monkeypatch):
    from coopik.run.checkpoint import ResultWriter

    real, calls = ResultWriter.write_summary, []

    def interrupted_once(self, result):
        if not calls:
            calls.append(1)
            raise KeyboardInterrupt
        return real(self, result)

    monkeypatch.setattr(ResultWriter, "write_summary", interrupted_once)
    argv = ["track", write(tmp_path, BASE + "  max_step: false\n"), "--out", tmp_path / "out", *QUIET]
    assert run(capsys, *argv)[0] == 130
    code, _, err = run(capsys, *argv, "--resume")
    assert code == 0, err


# ---- signals: Ctrl+C at any moment -----------------------------------------------------------------------


def _executable() -> str:
    beside = Path(sys.executable).with_name("coopik")
    found = str(beside) if beside.is_file() else shutil.which("coopik")
    if found is None:
        pytest.skip("the coopik executable is not installed")
    return found


def _restore_sigint() -> None:  # a test run started in the background ignores SIGINT; the child must not
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.mark.parametrize("when", [0.1, 0.3, 0.6, 1.0, 1.6, 2.4, "mid-run"])
def test_ctrl_c_at_any_moment_exits_130_in_one_line_and_the_folder_can_be_resumed(capsys, tmp_path, when):
    # a delay after the start [s], or "mid-run": 0.2 s after the first checkpoint of a slower (sde) run
    out = tmp_path / "run"
    m = 120 if when != "mid-run" else 200
    argv = ["track", str(EXAMPLES / "precise_circle.yaml"), "--out", str(out), "--points", str(m), *QUIET]
    argv += ["--algorithm", "sde"] if when == "mid-run" else []
    proc = subprocess.Popen(
        [_executable(), *argv], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=_restore_sigint
    )
    if when == "mid-run":
        deadline = time.monotonic() + 120
        while _checkpointed(out) == 0 and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.01)
        time.sleep(0.2)
    else:
        time.sleep(when)
    finished_first = proc.poll() is not None
    proc.send_signal(signal.SIGINT)
    stdout, err = proc.communicate(timeout=120)
    exiting = proc.returncode == -signal.SIGINT and not err.strip() and "time per point" in stdout
    if finished_first or exiting:
        # solved before the signal, or the signal came as Python exited (it then takes the default
        # action) after the whole run was saved and reported: nothing was interrupted
        assert proc.returncode in (0, 1, -signal.SIGINT), err
        assert coopik.TrackingResult.load(out).completed == m
    else:
        if proc.returncode != 130 and _before_main(err):
            pytest.xfail(
                "the signal came before cli.main() ran (Python's start-up or `import coopik.cli.commands`), "
                "where no handler of coopik's can be installed yet" + _import_cost()
            )
        assert proc.returncode == 130, err
        assert "Traceback" not in err, err
        lines = [line for line in err.splitlines() if line.strip()]
        assert len(lines) == 1 and "interrupted" in lines[0], err
    if (out / "summary.json").exists():  # what was saved loads, and the next run continues it
        saved = coopik.TrackingResult.load(out)
        assert saved.completed <= m and saved.dropped == 0
        if when == "mid-run":
            assert 0 < saved.completed < m, "not interrupted mid-run: make the run longer"
    code, _, err = run(capsys, *argv, "--resume")
    assert code in (0, 1), err  # sde may miss its 1e-4 m on a point; that is exit 1, not a failure here
    assert coopik.TrackingResult.load(out).completed == m


def _checkpointed(folder: Path) -> int:
    """The points the folder's summary.json counts; 0 before it exists (the first one is a header, with none)."""
    try:
        return int(json.loads((folder / "summary.json").read_text())["completed"])
    except FileNotFoundError:
        return 0


def _before_main(err: str) -> bool:
    """Whether stderr shows an interrupt that came before coopik's main() ran (no main frame in it)."""
    died = "KeyboardInterrupt" in err or "init_import_site" in err  # the latter: Python was importing site
    return died and re.search(r'cli\.py", line \d+, in main', err) is None


def _import_cost() -> str:
    probe = "import sys, time; t = time.perf_counter(); import coopik.cli.commands; print(time.perf_counter() - t, 'numba' in sys.modules)"
    seconds, heavy = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True).stdout.split()
    return f"; `import coopik.cli.commands` takes {float(seconds):.2f} s" + (
        " and loads numba (coopik/__init__.py is eager)" if heavy == "True" else ""
    )


SWALLOWER = """\
import os, signal, time
try:  # as trimesh guards its optional imports: a KeyboardInterrupt raised in here is lost
    os.kill(os.getpid(), signal.SIGINT)
    time.sleep(0.05)
except BaseException:
    pass
"""


@pytest.fixture
def sigint_handled():
    """SIGINT handled as in a terminal, even when this run inherited it ignored (a shell's
    background job ignores it, and coopik rightly keeps an inherited SIG_IGN)."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


def test_a_ctrl_c_during_an_import_that_swallows_it_still_exits_130_before_anything_is_written(
    capsys, tmp_path, monkeypatch, sigint_handled
):
    (tmp_path / "coopik_test_swallower.py").write_text(SWALLOWER)
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delitem(sys.modules, "coopik_test_swallower", raising=False)
    real = cli._preload

    def preload(args):
        import coopik_test_swallower  # noqa: F401

        real(args)

    monkeypatch.setattr(cli, "_preload", preload)
    out = tmp_path / "out"
    code, _, err = run(capsys, "track", write(tmp_path, BASE), "--out", out, *QUIET)
    check(code, err, 130, "coopik track: interrupted before it started; nothing was written")
    assert len([line for line in err.splitlines() if line.strip()]) == 1
    assert not out.exists()
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # the handler is given back
