"""coopik.goals: orientation targets and collision settings, resolved and measured against hand computations."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import coopik
from coopik import paper
from coopik.exceptions import SettingsError
from coopik.goals import (
    AXES,
    CollisionSettings,
    Orientation,
    as_collision,
    as_orientations,
    axis_angles,
    resolve_goals,
    rotation_angles,
)
from coopik.poses import from_path


def _yaw(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@pytest.mark.parametrize("name", list(AXES))
def test_every_named_tool_axis_is_its_unit_vector(name) -> None:
    axis = Orientation(axis=name, direction=(1.0, 0.0, 0.0)).tool_axis()
    np.testing.assert_array_equal(axis, AXES[name])


@pytest.mark.parametrize(
    ("values", "field"),
    [
        ({"axis": "w", "direction": (1, 0, 0)}, "axis"),
        ({"direction": (0, 0, 0)}, "direction"),
        ({"direction": (1, 0)}, "direction"),
        ({}, "direction"),
        ({"direction": (1, 0, 0), "rotation": np.eye(3)}, "direction"),
        ({"rotation": np.diag([1.0, 1.0, -1.0])}, "rotation"),
        ({"rotation": 2 * np.eye(3)}, "rotation"),
        ({"direction": (1, 0, 0), "frame": "tool"}, "frame"),
        ({"direction": (1, 0, 0), "weight": 0.0}, "weight"),
        ({"direction": (1, 0, 0), "weight": True}, "weight"),
    ],
)
def test_a_wrong_orientation_target_names_its_field(values, field) -> None:
    with pytest.raises(SettingsError) as err:
        Orientation(**values)
    assert err.value.field == field


def test_unknown_keys_and_wrong_lengths_are_refused() -> None:
    with pytest.raises(SettingsError) as err:
        Orientation.from_dict({"direction": [1, 0, 0], "up": 1})
    assert err.value.field == "up"
    with pytest.raises(SettingsError, match="2 end-effectors"):
        as_orientations([None], 2)
    with pytest.raises(SettingsError) as err:
        as_collision({"clearance": 0.02, "margin": 1})
    assert err.value.field == "margin"
    with pytest.raises(SettingsError) as err:
        CollisionSettings(clearance=-0.01)
    assert err.value.field == "clearance"


def test_collision_switches_and_all_free_targets_ask_for_nothing(youbot_pair) -> None:
    assert as_collision(None) is None and as_collision(False) is None
    assert as_collision(True) == CollisionSettings()
    assert as_collision({"clearance": 0.05}).clearance == 0.05
    assert resolve_goals(youbot_pair, [None, None], False) is None


def test_a_full_rotation_is_the_tool_x_and_z_axes_along_its_columns(youbot_pair) -> None:
    R = _yaw(0.3) @ np.array([[0.0, 0.0, 1.0], [0.0, -1.0, 0.0], [1.0, 0.0, 0.0]])
    goals = resolve_goals(youbot_pair, [None, Orientation(rotation=R)], points=4)
    assert goals.frames.tolist() == [1, 1]
    np.testing.assert_array_equal(goals.axes, [AXES["x"], AXES["z"]])
    np.testing.assert_allclose(goals.directions[2], [R[:, 0], R[:, 2]])


def test_object_frame_directions_turn_with_the_object(youbot_pair) -> None:
    poses = from_path(coopik.paths.rose(5), yaw="tangent")
    goals = resolve_goals(
        youbot_pair,
        [Orientation(direction=(0.0, 2.0, 0.0), frame="object"), Orientation(direction=(0.0, 0.0, 1.0))],
        points=5,
        object_rotations=poses.rotations,
    )
    for m in range(5):
        yaw = poses.yaws()[m]  # the object's y axis in the world: (-sin yaw, cos yaw, 0)
        np.testing.assert_allclose(goals.directions[m, 0], [-np.sin(yaw), np.cos(yaw), 0.0], atol=1e-12)
        np.testing.assert_array_equal(goals.directions[m, 1], [0.0, 0.0, 1.0])
    with pytest.raises(SettingsError, match="held object") as err:
        resolve_goals(youbot_pair, [Orientation(direction=(0, 1, 0), frame="object"), None], points=5)
    assert err.value.field == "frame"


def test_angles_agree_with_pinocchio_log3_down_to_tiny_and_up_to_pi() -> None:
    rng = np.random.default_rng(3)
    for angle in (1e-12, 1e-7, 0.3, 2.0, np.pi - 1e-9):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        R = pin.exp3(angle * axis)
        Q = pin.exp3(rng.normal(size=3))
        assert rotation_angles(Q @ R, Q) == pytest.approx(angle, rel=1e-6, abs=1e-15)
        u = np.cross(axis, [1.0, 0.0, 0.0])
        u /= np.linalg.norm(u)
        assert axis_angles(axis, pin.exp3(angle * u) @ axis) == pytest.approx(angle, rel=1e-6, abs=1e-15)


def test_measure_gives_the_angle_of_each_target_and_the_least_pair_distance(youbot_pair) -> None:
    robot = youbot_pair
    X = np.vstack([paper.x0(1), paper.x0(2)])
    _, rot = robot.placements(X)
    R = _yaw(0.2)
    goals = resolve_goals(
        robot, [Orientation(axis="-y", direction=(0.0, 0.0, 1.0)), Orientation(rotation=R)], True, points=2
    )
    errors, clearance = goals.measure(robot, X)
    for n in range(2):
        a = -rot[n, 0][:, 1]
        assert errors[n, 0] == pytest.approx(np.arccos(np.clip(a[2], -1, 1)), abs=1e-9)
        assert errors[n, 1] == pytest.approx(np.linalg.norm(pin.log3(R.T @ rot[n, 1])), abs=1e-9)
    np.testing.assert_allclose(clearance, goals.collision.pair_distances(X).min(axis=1), atol=1e-12)
    met = goals.met(errors, clearance, 1e-6)
    assert met.tolist() == [False, False]  # both far off the targets
    assert goals.met(np.full((2, 2), np.nan), np.full(2, 0.03), 1e-6).tolist() == [True, True]
    assert goals.met(np.full((2, 2), np.nan), np.array([0.03, 0.0199]), 1e-6).tolist() == [True, False]


def test_links_of_one_robot_that_never_keep_the_clearance_are_left_out(youbot_pair) -> None:
    # the youBot's link-2 hub stands 4.04 cm above its base box in every configuration
    near = resolve_goals(youbot_pair, None, {"clearance": 0.02}).collision
    far = resolve_goals(youbot_pair, None, {"clearance": 0.05}).collision
    names = {p.name for p in near.pairs} - {p.name for p in far.pairs}
    assert "mm1_base_link / mm1_arm_link_2" in names and "mm2_base_link / mm2_arm_link_2" in names
    assert all(p.kind == "within" for p in near.pairs if p.name in names)
    assert far.pairs and {p.kind for p in far.pairs} == {"within", "between"}


def test_object_rotations_must_be_one_rotation_per_point(youbot_pair) -> None:
    from coopik.exceptions import InputError

    target = [Orientation(direction=(0, 1, 0), frame="object"), None]
    with pytest.raises(InputError, match="3 rotations for a path of 5") as err:
        resolve_goals(youbot_pair, target, points=5, object_rotations=np.broadcast_to(np.eye(3), (3, 3, 3)))
    assert err.value.name == "object_rotations"
    with pytest.raises(InputError, match="not a rotation"):
        resolve_goals(youbot_pair, target, points=1, object_rotations=2 * np.eye(3)[None])


def test_a_full_rotation_asks_each_of_its_axes_within_the_angle_over_root_two(youbot_pair) -> None:
    goals = resolve_goals(youbot_pair, [Orientation(direction=(0, 1, 0)), Orientation(rotation=np.eye(3))], points=1)
    eps = 1e-3
    chords = goals.chord_tolerances(eps)
    np.testing.assert_allclose(chords, 2 * np.sin(np.array([eps, eps / np.sqrt(2), eps / np.sqrt(2)]) / 2))
    # the error rotation (b, 0, b): each axis off by about b, the rotation by sqrt(2) b
    b = 0.999 * eps / np.sqrt(2)
    R = pin.exp3(np.array([b, 0.0, b]))
    x_err = axis_angles(R[:, 0], np.array([1.0, 0.0, 0.0]))
    z_err = axis_angles(R[:, 2], np.array([0.0, 0.0, 1.0]))
    assert max(x_err, z_err) < eps / np.sqrt(2) < rotation_angles(R, np.eye(3)) < eps
    weights = goals.for_tolerances(1e-9, 1e-12).weights
    np.testing.assert_allclose(weights, 1e-9 / goals.chord_tolerances(1e-12))
    assert (goals.for_tolerances(1e-9, 1e-3).weights == 1.0).all()


def test_common_slips_get_messages_that_say_what_to_give(youbot_pair, tmp_path) -> None:
    with pytest.raises(SettingsError, match="one target") as err:
        as_orientations("z", 2)
    assert err.value.field == "orientation"
    assert Orientation(direction=(0, 1, 0), weight=np.float32(2.0)).weight == 2.0
    assert CollisionSettings(clearance=np.float64(0.03)).clearance == 0.03
    with pytest.raises(SettingsError, match="no such file") as err:
        CollisionSettings(srdf=str(tmp_path / "missing.srdf"))
    assert err.value.field == "srdf"
    with pytest.raises(SettingsError, match=r"\{'clearance': 0.02\}"):
        as_collision(0.02)


def test_the_pairs_left_out_automatically_are_in_the_summary(youbot_pair) -> None:
    summary = resolve_goals(youbot_pair, None, {"clearance": 0.05}).summary()
    assert ["mm1_base_link", "mm1_arm_link_2"] in summary["auto_disabled"]
    assert resolve_goals(youbot_pair, None, True).summary()["auto_disabled"] == []


def test_collision_avoidance_on_a_robot_without_collision_geometry_warns_that_nothing_is_checked() -> None:
    from pathlib import Path

    xacro = Path(__file__).resolve().parents[2] / "examples" / "models" / "planar_pair.urdf.xacro"
    robot = coopik.CooperativeRobot.from_file(xacro, ["r1_tool", "r2_tool"], xacro_args={"base_type": "planar"})
    with pytest.warns(
        UserWarning, match="collision avoidance asked for, but the robot has no collision geometry: nothing checked"
    ):
        goals = resolve_goals(robot, collision=CollisionSettings(clearance=0.02))
    assert goals.collision.n_pairs == 0
    _, clearance = goals.measure(robot, robot.middle[None])
    assert np.isposinf(clearance).all()  # what the summary must not print as "least inf m"


def test_a_robot_with_collision_geometry_gives_no_nothing_checked_warning(youbot_pair) -> None:
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error", UserWarning)
        goals = resolve_goals(youbot_pair, collision=CollisionSettings(clearance=0.021))
    assert goals.collision.n_pairs > 0


def test_a_point_with_one_end_effector_on_its_orientation_target_and_another_off_it_is_not_met(youbot_pair) -> None:
    down = Orientation(axis="z", direction=(0.0, 0.0, -1.0))
    goals = resolve_goals(youbot_pair, orientation=[down, down], points=4)
    tolerance = 1e-3  # [rad]
    errors = np.array([[0.0, 0.0], [0.0, 0.5], [0.5, 0.0], [0.5, 0.5]])  # on/on, on/off, off/on, off/off
    np.testing.assert_array_equal(goals.met(errors, None, tolerance), [True, False, False, False])
    free = resolve_goals(youbot_pair, orientation=[down, None], points=2)
    np.testing.assert_array_equal(free.met(np.array([[0.0, np.nan], [0.5, np.nan]]), None, tolerance), [True, False])
