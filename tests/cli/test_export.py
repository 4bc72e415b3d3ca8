"""Tests of ``coopik track`` with task.timing and of ``coopik export``: motion.csv, the bag and the JSON read back.

A youBot-and-TIAGo team (examples/tasks/team_youbot_tiago.yaml, 4 points) is tracked and timed
once by the command line; its bag is read back with rosbags' reader and compared with its
motion.csv, topic by topic. The youBot pair's circle (5 points) shows that an untimed run's
files are those of a run before timing existed, and that timing only adds to them.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from coopik import TimedMotion, TrackingResult
from coopik.cli import commands as cli
from coopik.motion.trajectory import MOTION
from coopik.run.result_files import METRICS, SUMMARY, TRAJECTORY

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "tasks"
POINTS = 4
TEAM_TOPICS = {f"/{ns}/{t}" for ns in ("mm1", "tg") for t in ("joint_trajectory", "joint_states", "base_path")}


def _task(tmp_path: Path, example: str, timing: dict | None) -> Path:
    """``example`` with ``timing`` as its task.timing (None: as shipped), written beside the test."""
    data = yaml.safe_load((EXAMPLES / example).read_text())
    data.pop("output", None)
    # a few points of a whole path are steps larger than the default allowed step: the files, not
    # the continuity (tests/run/test_continuity.py), are what is tested here
    data["task"]["max_step"] = False
    if timing is not None:
        data["task"]["timing"] = timing
    path = tmp_path / example
    path.write_text(yaml.safe_dump(data))
    return path


def _track(task: Path, out: Path, points: int, *flags: str) -> int:
    argv = ["track", str(task), "--out", str(out), "--points", str(points), "--no-html", "--no-progress", *flags]
    return cli.main(argv)


@pytest.fixture(scope="module")
def team_run(tmp_path_factory):
    """The team's timed run folder (object speed 0.1 m/s), tracked by ``coopik track``."""
    tmp = tmp_path_factory.mktemp("team")
    out = tmp / "run"
    assert _track(_task(tmp, "team_youbot_tiago.yaml", {"object_speed": 0.1}), out, POINTS) == 0
    return out


@pytest.fixture(scope="module")
def team_motion(team_run):
    return TimedMotion.read_csv(team_run / MOTION)


def _bag(path: Path) -> dict[str, list]:
    """topic -> its deserialised messages, in order, read with rosbags' reader."""
    from rosbags.highlevel import AnyReader

    out: dict[str, list] = {}
    with AnyReader([path]) as reader:
        for connection in reader.connections:
            out[connection.topic] = []
        for connection, _, raw in reader.messages():
            out[connection.topic].append(reader.deserialize(raw, connection.msgtype))
    return out


def _columns(motion: TimedMotion, prefix: str, names: list[str]) -> list[int]:
    return [motion.joint_names.index(prefix + n) for n in names]


@pytest.mark.slow
def test_a_timed_track_writes_motion_csv_each_points_time_and_the_timing(team_run, team_motion):
    assert (team_run / "timing.png").is_file()
    summary = json.loads((team_run / SUMMARY).read_text())
    timing = summary["timing"]
    assert timing["duration"] == team_motion.duration and len(timing["limiting"]) == POINTS - 1
    rows = [line.split(",") for line in (team_run / TRAJECTORY).read_text().splitlines()]
    assert rows[0] == ["k", *summary["joint_names"], "t"]
    times = np.array([float(r[-1]) for r in rows[1:]])
    x = np.array([[float(v) for v in r[1:-1]] for r in rows[1:]])
    at = np.searchsorted(team_motion.t, times)
    assert np.array_equal(team_motion.t[at], times)  # each solved point is a sample of motion.csv ...
    assert np.abs(team_motion.q[at] - x).max() <= 1e-9  # ... where the motion is at the solved configuration
    result = TrackingResult.load(team_run)  # the t column is read past: no point dropped
    assert result.dropped == 0 and np.array_equal(result.x, x) and result.joint_names == summary["joint_names"]


@pytest.mark.slow
def test_the_bag_holds_one_joint_trajectory_per_robot_equal_to_motion_csv(team_run, team_motion, tmp_path):
    bag = tmp_path / "bag"
    assert cli.main(["export", str(team_run), "--format", "ros2-bag", "--out", str(bag)]) == 0
    topics = _bag(bag)
    assert set(topics) == TEAM_TOPICS
    for ns, prefix in (("mm1", "mm1_"), ("tg", "tg_")):
        (trajectory,) = topics[f"/{ns}/joint_trajectory"]
        names = list(trajectory.joint_names)
        assert all(not n.startswith(prefix) and "base" not in n for n in names)  # its own names, the base apart
        cols = _columns(team_motion, prefix, names)
        points = trajectory.points
        assert len(points) == team_motion.t.size
        for kind, values in (("positions", team_motion.q), ("velocities", team_motion.qd)):
            assert np.array_equal(np.array([getattr(p, kind) for p in points]), values[:, cols]), kind
        assert np.array_equal(np.array([p.accelerations for p in points]), team_motion.qdd[:, cols])
        stamps = np.array([p.time_from_start.sec + 1e-9 * p.time_from_start.nanosec for p in points])
        assert np.abs(stamps - team_motion.t).max() <= 1e-9
        states = topics[f"/{ns}/joint_states"]
        assert len(states) == team_motion.t.size and list(states[-1].name) == names
        assert np.array_equal(states[-1].position, team_motion.q[-1, cols])


@pytest.mark.slow
def test_the_base_paths_are_the_bases_world_poses(team_run, team_motion, tmp_path):
    bag = tmp_path / "bag"
    assert cli.main(["export", str(team_run), "--format", "ros2-bag", "--out", str(bag)]) == 0
    topics = _bag(bag)
    xy = {
        ns: np.array([[p.pose.position.x, p.pose.position.y] for p in topics[f"/{ns}/base_path"][0].poses])
        for ns in ("mm1", "tg")
    }
    q = team_motion.q
    name = team_motion.joint_names.index
    # the youBot stands at the world origin and moves by its own base_x, base_y joints
    assert np.abs(xy["mm1"] - q[:, [name("mm1_base_x"), name("mm1_base_y")]]).max() <= 1e-9
    # TIAGo's planar base sits at (0.6, -1.2) turned by pi/2: its x, y are along the world's y, -x
    x, y = q[:, name("tg_base:x")], q[:, name("tg_base:y")]
    assert np.abs(xy["tg"] - np.column_stack([0.6 - y, -1.2 + x])).max() <= 1e-9
    assert topics["/tg/base_path"][0].header.frame_id == "world"


@pytest.mark.slow
def test_the_json_holds_the_same_joint_trajectories(team_run, team_motion, tmp_path):
    out = tmp_path / "motion.json"
    assert cli.main(["export", str(team_run), "--format", "json", "--out", str(out)]) == 0
    messages = json.loads(out.read_text())
    assert set(messages) == {"/mm1/joint_trajectory", "/tg/joint_trajectory"}
    for topic, prefix in (("/mm1/joint_trajectory", "mm1_"), ("/tg/joint_trajectory", "tg_")):
        message = messages[topic]
        cols = _columns(team_motion, prefix, message["joint_names"])
        assert np.array_equal([p["positions"] for p in message["points"]], team_motion.q[:, cols])
        assert np.array_equal([p["accelerations"] for p in message["points"]], team_motion.qdd[:, cols])
        last = message["points"][-1]["time_from_start"]
        assert abs(last["sec"] + 1e-9 * last["nanosec"] - team_motion.duration) <= 1e-9


@pytest.mark.slow
def test_a_folder_without_motion_csv_is_timed_with_the_defaults_and_says_so(team_run, tmp_path, capsys):
    folder = tmp_path / "untimed"
    shutil.copytree(team_run, folder)
    (folder / MOTION).unlink()
    assert cli.main(["export", str(folder), "--format", "json", "--out", str(tmp_path / "m.json")]) == 0
    assert "has no motion.csv; timing it with coopik.retime's defaults" in capsys.readouterr().err


def test_export_refuses_a_missing_folder_with_exit_2_and_one_line(tmp_path, capsys):
    assert cli.main(["export", str(tmp_path / "nowhere"), "--format", "json", "--out", str(tmp_path / "m.json")]) == 2
    err = capsys.readouterr().err
    assert "coopik export: error: no such results folder" in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1


def test_export_refuses_a_folder_that_holds_no_run_with_exit_2(tmp_path, capsys):
    assert cli.main(["export", str(tmp_path), "--format", "json", "--out", str(tmp_path / "m.json")]) == 2
    assert "is not a coopik results folder" in capsys.readouterr().err


def test_export_refuses_an_unknown_format_with_exit_2(tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_:
        cli.main(["export", str(tmp_path), "--format", "ros1-bag", "--out", str(tmp_path / "b")])
    assert exit_.value.code == 2
    assert "invalid choice: 'ros1-bag' (choose from 'ros2-bag', 'json')" in capsys.readouterr().err


@pytest.mark.slow
def test_export_refuses_to_write_a_bag_over_an_existing_path(team_run, tmp_path, capsys):
    (tmp_path / "bag").mkdir()
    assert cli.main(["export", str(team_run), "--format", "ros2-bag", "--out", str(tmp_path / "bag")]) == 2
    assert "exists already" in capsys.readouterr().err


@pytest.mark.slow
def test_an_untimed_run_writes_todays_files_and_timing_only_adds_the_t_column(tmp_path):
    untimed, timed = tmp_path / "untimed", tmp_path / "timed"
    assert _track(_task(tmp_path, "precise_circle.yaml", None), untimed, 5, "--no-plots") == 0
    assert _track(_task(tmp_path, "precise_circle.yaml", {"object_speed": 0.1}), timed, 5, "--no-plots") == 0
    assert not (untimed / MOTION).exists() and "timing" not in json.loads((untimed / SUMMARY).read_text())
    plain = (untimed / TRAJECTORY).read_text().splitlines()
    assert plain[0].split(",")[-1] == "mm2_arm_joint_5"  # no t column
    with_times = (timed / TRAJECTORY).read_text().splitlines()
    assert [line.rsplit(",", 1)[0] for line in with_times] == plain
    # the checksums in metrics.csv are the same: they cover the trajectory rows without t
    checksum = [line.split(",")[-2] for line in (untimed / METRICS).read_text().splitlines()]
    assert checksum == [line.split(",")[-2] for line in (timed / METRICS).read_text().splitlines()]
