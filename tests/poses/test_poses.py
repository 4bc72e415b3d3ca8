"""Tests of coopik.poses: object poses, their builders and CSV files, grasps, rotation helpers."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from coopik import paper, paths, poses
from coopik.exceptions import InputError, TaskError

DATA = Path(__file__).resolve().parents[1] / "data"
H = np.pi / 2
BAR_GRASPS = np.array([[0.0, 0.25, 0.0], [0.0, -0.25, 0.0]])  # ±0.25 m on the bar's y axis


def wrapped(angle):
    """``angle`` in (-pi, pi]."""
    return np.angle(np.exp(1j * np.asarray(angle)))


def rot_x(a):
    return np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])


def rot_y(a):
    return np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])


def rot_z(a):
    return np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])


# ---- grasps: p_k* = p_obj + R_obj g_k --------------------------------------------------------


def test_bar_along_x_with_yaw_0_has_its_grasps_at_y_plus_minus_a_quarter():
    bar = poses.from_path([[0.6, 0.0, 0.5]], yaw=0.0)
    np.testing.assert_allclose(
        poses.grasp_targets(bar, BAR_GRASPS), [[[0.6, 0.25, 0.5], [0.6, -0.25, 0.5]]], atol=1e-15
    )


def test_a_quarter_turn_moves_the_grasps_onto_the_x_axis():
    bar = poses.from_path([[0.6, 0.0, 0.5]], yaw=H)
    np.testing.assert_allclose(poses.grasp_targets(bar, BAR_GRASPS), [[[0.35, 0.0, 0.5], [0.85, 0.0, 0.5]]], atol=1e-15)


def test_the_papers_relative_vector_is_the_case_of_an_object_that_never_turns():
    path = paths.circular(200)
    held = poses.from_path(path, rotation=np.eye(3))
    grasps = poses.world_offsets_as_grasps(paper.RELATIVE)
    np.testing.assert_array_equal(grasps, [[0.0, 0.0, 0.0], [0.0, -0.5, 0.0]])
    targets = poses.grasp_targets(held, grasps)
    np.testing.assert_array_equal(targets[:, 0], path)  # p1*
    np.testing.assert_array_equal(targets[:, 1], path + paper.RELATIVE[0])  # p1* + relative
    master, relative = poses.master_and_relative(held, grasps)
    np.testing.assert_array_equal(master, path)
    np.testing.assert_array_equal(relative, np.broadcast_to(paper.RELATIVE, (200, 1, 3)))


def test_world_offsets_accept_one_vector_and_refuse_other_shapes():
    np.testing.assert_array_equal(poses.world_offsets_as_grasps([0.1, 0.2, 0.3]), [[0, 0, 0], [0.1, 0.2, 0.3]])
    with pytest.raises(InputError) as err:
        poses.world_offsets_as_grasps([[0.1, 0.2]])
    assert err.value.name == "relative"


def test_master_and_relative_turn_with_the_object():
    bar = poses.from_path([[0.0, 0.0, 0.5], [1.0, 0.0, 0.5]], yaw=[0.0, H])
    master, relative = poses.master_and_relative(bar, BAR_GRASPS)
    np.testing.assert_allclose(master, [[0.0, 0.25, 0.5], [0.75, 0.0, 0.5]], atol=1e-15)
    assert relative.shape == (2, 1, 3)
    np.testing.assert_allclose(relative[:, 0], [[0.0, -0.5, 0.0], [0.5, 0.0, 0.0]], atol=1e-15)


def test_gripper_rotations_compose_the_object_and_the_grasp():
    bar = poses.from_path([[0.0, 0.0, 0.5]], yaw=H)
    grips = poses.gripper_rotations(bar, np.stack([np.eye(3), rot_x(np.pi)]))
    assert grips.shape == (1, 2, 3, 3)
    np.testing.assert_allclose(grips[0, 0], rot_z(H), atol=1e-15)
    np.testing.assert_allclose(grips[0, 1], [[0, 1, 0], [1, 0, 0], [0, 0, -1]], atol=1e-15)


@pytest.mark.parametrize("grasps", [[0.0, 0.25, 0.0], [[0.0, 0.25]], [[np.nan, 0, 0]], "bar"])
def test_bad_grasps_are_refused(grasps):
    with pytest.raises(InputError) as err:
        poses.grasp_targets(poses.from_path([[0, 0, 0]], yaw=0.0), grasps)
    assert err.value.name == "grasps"


# ---- from_path: the heading ------------------------------------------------------------------


def test_a_circles_tangent_yaw_is_its_polar_angle_plus_a_quarter_turn():
    path = paths.circular(200, center=(0.6, 0.1))
    yaw = poses.tangent_yaw(path)
    polar = np.arctan2(path[:, 1] - 0.1, path[:, 0] - 0.6)
    np.testing.assert_allclose(wrapped(yaw - polar - H), 0.0, atol=1e-9)
    assert yaw[-1] - yaw[0] == pytest.approx(2 * np.pi, abs=1e-12)  # unwrapped, one turn, ends consistent
    np.testing.assert_allclose(poses.from_path(path).yaws(), yaw, atol=1e-12)


def test_the_rose_yaw_never_jumps_and_its_ends_agree():
    yaw = poses.tangent_yaw(paths.rose(200))
    assert np.max(np.abs(np.diff(yaw))) < 0.5
    turns = (yaw[-1] - yaw[0]) / (2 * np.pi)
    assert turns == pytest.approx(round(turns), abs=1e-9)


def test_an_open_path_takes_one_sided_tangents_and_pauses_keep_their_heading():
    path = np.array([[0, 0, 0], [1, 1, 0], [1, 1, 0], [1, 1, 0], [1, 1, 0.5], [1, 2, 0.5]], dtype=float)
    yaw = poses.tangent_yaw(path)
    # points 2 and 3 see (1, 1) on both sides, no xy motion: they keep point 1's heading
    np.testing.assert_allclose(yaw, [np.pi / 4, np.pi / 4, np.pi / 4, np.pi / 4, H, H], atol=1e-15)


def test_a_path_without_xy_motion_has_no_tangent():
    with pytest.raises(InputError) as err:
        poses.from_path([[0, 0, 0], [0, 0, 1], [0, 0, 2]])
    assert err.value.name == "yaw"
    poses.from_path([[0, 0, 0], [0, 0, 1]], yaw=0.5)  # a fixed heading is fine


def test_a_fixed_rotation_is_held_along_the_path():
    held = poses.from_path(paths.rose(10), rotation=rot_x(0.3))
    assert len(held) == 10
    np.testing.assert_array_equal(held.rotations, np.broadcast_to(rot_x(0.3), (10, 3, 3)))
    per_point = np.stack([rot_y(a) for a in np.linspace(0, 1, 10)])
    np.testing.assert_array_equal(poses.from_path(paths.rose(10), rotation=per_point).rotations, per_point)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"yaw": "normal"}, "yaw"),
        ({"yaw": [0.0, 1.0]}, "yaw"),
        ({"yaw": True}, "yaw"),
        ({"yaw": np.nan}, "yaw"),
        ({"yaw": 0.0, "rotation": np.eye(3)}, "rotation"),
        ({"rotation": 2 * np.eye(3)}, "rotation"),
        ({"rotation": np.stack([np.eye(3)] * 2)}, "rotation"),
    ],
)
def test_from_path_refuses_bad_headings(kwargs, name):
    with pytest.raises(InputError) as err:
        poses.from_path(paths.rose(5), **kwargs)
    assert err.value.name == name


# ---- from_waypoints: straight lines and SLERP ------------------------------------------------


@pytest.mark.parametrize("as_yaws", [False, True])
def test_halfway_between_yaw_0_and_a_quarter_turn_is_an_eighth_turn(as_yaws):
    orientations = [0.0, H] if as_yaws else poses.yaw_rotation(np.array([0.0, H]))
    mid = poses.from_waypoints([[0, 0, 0], [1, 0, 0]], orientations, points=3)
    np.testing.assert_allclose(mid.positions, [[0, 0, 0], [0.5, 0, 0], [1, 0, 0]], atol=1e-15)
    np.testing.assert_allclose(mid.yaws(), [0.0, np.pi / 4, H], atol=1e-12)
    np.testing.assert_allclose(mid.rotations[1], rot_z(np.pi / 4), atol=1e-12)


def test_slerp_takes_the_short_arc_between_rotations_and_yaws_keep_long_turns():
    ends = [[0, 0, 0], [1, 0, 0]]
    short = poses.from_waypoints(ends, poses.yaw_rotation(np.array([0.0, 3 * H])), points=3)
    np.testing.assert_allclose(wrapped(short.yaws()), [0.0, -np.pi / 4, -H], atol=1e-12)
    long = poses.from_waypoints(ends, [0.0, 3 * H], points=3)
    np.testing.assert_allclose(long.yaws(), [0.0, 3 * np.pi / 4, 3 * H], atol=1e-12)
    full = poses.from_waypoints(ends, [0.0, 2 * np.pi], points=5)
    np.testing.assert_allclose(full.yaws(), [0.0, H, np.pi, 3 * H, 2 * np.pi], atol=1e-12)


def test_slerp_turns_at_a_constant_rate_about_one_axis_whatever_the_sign():
    axis = np.array([1.0, 2.0, -2.0]) / 3.0
    q0 = poses.quaternion_from_rotation(np.eye(3)[None])
    q1 = poses.quaternion_from_rotation(pin.exp3(2.5 * axis)[None])
    u = np.linspace(0.0, 1.0, 6)
    for sign in (1.0, -1.0):  # q1 and -q1 are the same rotation
        q = poses.slerp(np.repeat(q0, 6, 0), np.repeat(sign * q1, 6, 0), u)
        np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-15)
        for uk, rk in zip(u, poses.rotation_from_quaternion(q), strict=True):
            np.testing.assert_allclose(pin.log3(rk), 2.5 * uk * axis, atol=1e-12)


def test_slerp_of_nearly_equal_quaternions_stays_exact():
    q0 = poses.quaternion_from_rotation(rot_z(1e-12)[None])
    q = poses.slerp(q0, poses.quaternion_from_rotation(np.eye(3)[None]), np.array([0.5]))
    np.testing.assert_allclose(poses.rotation_from_quaternion(q)[0], rot_z(5e-13), atol=1e-15)


def test_waypoints_are_sampled_by_arc_length():
    ways = [[0, 0, 0], [1, 0, 0], [1, 3, 0]]  # 4 m long
    out = poses.from_waypoints(ways, [0.0, 0.0, np.pi], points=5)
    np.testing.assert_allclose(out.positions, [[0, 0, 0], [1, 0, 0], [1, 1, 0], [1, 2, 0], [1, 3, 0]], atol=1e-15)
    np.testing.assert_allclose(out.yaws(), [0, 0, np.pi / 3, 2 * np.pi / 3, np.pi], atol=1e-12)


def test_waypoints_with_times_may_turn_in_place():
    ways = [[0, 0, 0], [1, 0, 0], [1, 0, 0]]
    rotations = poses.yaw_rotation(np.array([0.0, 0.0, H]))
    out = poses.from_waypoints(ways, rotations, points=4, times=[0.0, 1.0, 3.0])
    np.testing.assert_allclose(out.positions, [[0, 0, 0], [1, 0, 0], [1, 0, 0], [1, 0, 0]], atol=1e-15)
    np.testing.assert_allclose(out.yaws(), [0, 0, np.pi / 4, H], atol=1e-12)
    with pytest.raises(InputError, match="give times") as err:
        poses.from_waypoints(ways, rotations, points=4)
    assert err.value.name == "positions"


@pytest.mark.parametrize(
    ("args", "kwargs", "name"),
    [
        (([[0, 0, 0]], [0.0]), {}, "positions"),
        (([[0, 0, 0], [1, 0, 0]], [0.0, 1.0, 2.0]), {}, "orientations"),
        (([[0, 0, 0], [1, 0, 0]], np.stack([np.eye(3)] * 3)), {}, "orientations"),
        (([[0, 0, 0], [1, 0, 0]], np.stack([np.eye(3), -np.eye(3)])), {}, "orientations"),
        (([[0, 0, 0], [1, 0, 0]], [0.0, 1.0], 1), {}, "points"),
        (([[0, 0, 0], [1, 0, 0]], [0.0, 1.0], 10**9), {}, "points"),
        (([[0, 0, 0], [1, 0, 0]], [0.0, 1.0]), {"times": [1.0, 1.0]}, "times"),
        (([[0, 0, 0], [1, 0, 0]], [0.0, 1.0]), {"times": [0.0]}, "times"),
        (([[1, 0, 0], [1, 0, 0]], [0.0, 0.0]), {}, "positions"),
    ],
)
def test_from_waypoints_refuses_bad_input(args, kwargs, name):
    with pytest.raises(InputError) as err:
        poses.from_waypoints(*args, **kwargs)
    assert err.value.name == name


# ---- rotation helpers ------------------------------------------------------------------------


def _rotations():
    rng = np.random.default_rng(7)
    random = [pin.Quaternion(*(q / np.linalg.norm(q))).toRotationMatrix() for q in rng.normal(size=(20, 4))]
    # the identity, and half turns, which exercise each branch of the conversion
    special = [np.eye(3), rot_x(np.pi), rot_y(np.pi), rot_z(np.pi), pin.exp3(np.pi * np.array([1, 1, 0]) / np.sqrt(2))]
    return np.array(special + random)


def test_quaternion_round_trips_and_agrees_with_pinocchio():
    rotations = _rotations()
    q = poses.quaternion_from_rotation(rotations)
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-15)
    assert np.all(q[:, 3] >= 0.0)
    np.testing.assert_allclose(poses.rotation_from_quaternion(q), rotations, atol=1e-14)
    for qk, rk in zip(q, rotations, strict=True):
        ref = pin.Quaternion(rk).coeffs()
        assert min(np.abs(qk - ref).max(), np.abs(qk + ref).max()) < 1e-14
    back = poses.quaternion_from_rotation(poses.rotation_from_quaternion(q))
    np.testing.assert_allclose(back, q, atol=1e-14)


def test_rpy_matches_pinocchio_and_yaw_is_a_z_rotation():
    angles = np.random.default_rng(3).uniform(-3, 3, size=(10, 3))
    ours = poses.rpy_rotation(angles[:, 0], angles[:, 1], angles[:, 2])
    for a, r in zip(angles, ours, strict=True):
        np.testing.assert_allclose(r, pin.rpy.rpyToMatrix(*a), atol=1e-15)
    np.testing.assert_allclose(poses.yaw_rotation(np.array([0.7]))[0], rot_z(0.7), atol=1e-16)


# ---- ObjectPoses checks -----------------------------------------------------------------------


@pytest.mark.parametrize(
    ("rotation", "what"),
    [
        (1.01 * np.eye(3), "not a rotation"),
        (np.diag([1.0, 1.0, -1.0]), "det R = -1"),  # a reflection
        (rot_z(0.3) + 1e-6, "not a rotation"),
        (np.full((3, 3), np.nan), "NaN"),
    ],
)
def test_bad_rotations_are_refused(rotation, what):
    with pytest.raises(InputError, match=what) as err:
        poses.ObjectPoses(np.zeros((2, 3)), np.stack([np.eye(3), rotation]))
    assert err.value.name == "rotations"
    if what == "not a rotation":
        assert "rotations[1]" in str(err.value)


def test_poses_check_their_shapes_and_are_read_only():
    with pytest.raises(InputError) as err:
        poses.ObjectPoses(np.zeros((2, 3)), np.stack([np.eye(3)] * 3))
    assert err.value.name == "rotations"
    with pytest.raises(InputError) as err:
        poses.ObjectPoses(np.zeros((2, 2)), np.stack([np.eye(3)] * 2))
    assert err.value.name == "positions"
    with pytest.raises(InputError):
        poses.ObjectPoses(np.zeros((2, 3)), np.eye(3))
    nearly = rot_z(0.3) + 1e-12  # within the 1e-9 tolerance
    held = poses.ObjectPoses(np.zeros((1, 3)), nearly[None])
    with pytest.raises(ValueError):
        held.positions[0, 0] = 1.0
    with pytest.raises(ValueError):
        held.rotations[0, 0, 0] = 1.0


# ---- CSV files --------------------------------------------------------------------------------


def test_csv_with_yaw():
    held = poses.from_csv(DATA / "poses_yaw.csv")
    np.testing.assert_array_equal(held.positions, [[0.4, 0, 0.5], [0.8, 0, 0.5]])
    np.testing.assert_allclose(held.rotations, [np.eye(3), rot_z(H)], atol=1e-15)


def test_csv_with_quaternions():
    held = poses.from_csv(DATA / "poses_quaternion.csv")
    np.testing.assert_array_equal(held.positions, [[0.4, 0, 0.5], [0.8, 0.1, 0.5], [0.8, 0.2, 0.5]])
    np.testing.assert_allclose(held.rotations, [rot_z(H), rot_x(np.pi), np.eye(3)], atol=1e-15)


def test_csv_with_roll_pitch_yaw_in_any_order_and_case_with_other_columns():
    held = poses.from_csv(DATA / "poses_rpy.csv")
    np.testing.assert_array_equal(held.positions, [[0.4, 0, 0.5], [0.5, 0, 0.5], [0.6, 0, 0.5]])
    np.testing.assert_allclose(held.rotations, [rot_x(H), rot_y(H), rot_z(np.pi)], atol=1e-15)


def test_csv_round_trip_and_resampling(tmp_path):
    held = poses.from_path(paths.rose(37))
    back = poses.from_csv(poses.to_csv(tmp_path / "rose.csv", held))
    np.testing.assert_array_equal(back.positions, held.positions)
    np.testing.assert_allclose(back.rotations, held.rotations, atol=1e-15)
    resampled = poses.from_csv(DATA / "poses_yaw.csv", points=3)
    np.testing.assert_allclose(resampled.positions[1], [0.6, 0, 0.5], atol=1e-15)
    np.testing.assert_allclose(resampled.yaws(), [0, np.pi / 4, H], atol=1e-12)


def test_csv_errors_name_the_file_each_line_and_column():
    file = DATA / "poses_bad.csv"
    with pytest.raises(TaskError) as err:
        poses.from_csv(file)
    assert err.value.file == str(file)
    found = [(p.field, p.line) for p in err.value.problems]
    assert found == [("qx", 3), ("qw", 4), ("qx,qy,qz,qw", 5)]
    text = str(err.value)
    assert text.startswith(f"{file}: 3 problems:")
    assert "line 3: qx: expected a finite number" in text and "'zero'" in text
    assert "line 4: qw: expected 7 values" in text
    assert "line 5: qx,qy,qz,qw: expected a unit quaternion" in text and "norm 2" in text


@pytest.mark.parametrize(
    ("content", "field", "line", "words"),
    [
        ("x,y,z\n0,0,0\n", "yaw", 1, "no orientation column"),
        ("x,y,yaw\n0,0,0\n", "z", 1, "missing column"),
        ("x,y,z,qx,qy,qw\n0,0,0,0,0,1\n", "qz", 1, "the quaternion format needs qx, qy, qz, qw"),
        ("x,y,z,roll,yaw\n0,0,0,0,0\n", "pitch", 1, "the rpy format needs roll, pitch, yaw"),
        ("x,y,z,yaw,qx,qy,qz,qw\n0,0,0,0,0,0,0,1\n", "yaw", 1, "not both"),
        ("x,y,z,yaw,x\n0,0,0,0,0\n", "x", 1, "column given twice"),
        ("# poses\n0,0,0,0\n", "x", 2, "expected a header row"),
        ("x,y,z,yaw\n0,0,0,inf\n", "yaw", 2, "finite number [rad]"),
        ("x,y,z,yaw\n0,0,0,0,9\n", "row", 2, "expected 4 values"),
        ("x,y,z,yaw\n", "x", None, "no poses"),
        ("", "x", None, "empty"),
    ],
)
def test_csv_problems(tmp_path, content, field, line, words):
    file = tmp_path / "poses.csv"
    file.write_text(content)
    with pytest.raises(TaskError) as err:
        poses.from_csv(file)
    assert err.value.file == str(file)
    assert [(p.field, p.line) for p in err.value.problems] == [(field, line)]
    assert words in err.value.problems[0].message
    assert str(err.value).startswith(str(file) + (f", line {line}" if line else "") + f": {field}: ")


def test_missing_csv_file(tmp_path):
    with pytest.raises(TaskError, match="pose file not found") as err:
        poses.from_csv(tmp_path / "nope.csv")
    assert err.value.file == str(tmp_path / "nope.csv")
    with pytest.raises(TaskError, match="it is a folder"):
        poses.from_csv(tmp_path)
