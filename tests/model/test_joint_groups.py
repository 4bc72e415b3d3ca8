"""Tests of coopik.model.joint_groups: robots and their base and arms found from the model, not from names.

Models: the paper's youBot pair, three youBots, tiago_dual (one robot on a fixed base: a
prismatic torso lift, then two arms), the planar pair (a planar or a floating joint as each
base), a team (its members' prefixes), a UR5 (a fixed arm whose joints turn a whole revolution)
and the mimic gripper (followers are no variables). The name-only fallback is checked on the
same names.
"""

from __future__ import annotations

from pathlib import Path

import pytest

import coopik
from coopik.model.joint_groups import JointGroup, by_robot, joint_groups, joint_groups_from_names, team_prefixes

ROOT = Path(__file__).resolve().parents[2]
PLANAR_PAIR = ROOT / "examples" / "models" / "planar_pair.urdf.xacro"
YOUBOT_ARM = ("q1", "q2", "q3", "q4", "q5")


def summary(groups: list[JointGroup]) -> list[tuple]:
    return [(g.robot, g.part, g.name, g.indices, g.labels, g.unit) for g in groups]


def assert_partition(groups: list[JointGroup], dof: int) -> None:
    """Every decision variable is in exactly one group."""
    columns = [c for g in groups for c in g.indices]
    assert sorted(columns) == list(range(dof))


@pytest.fixture(scope="module")
def three_youbots() -> coopik.CooperativeRobot:
    return coopik.CooperativeRobot.from_file(
        ROOT / "urdf" / "three_youbots.urdf.xacro", ["mm1_tool", "mm2_tool", "mm3_tool"]
    )


@pytest.fixture(scope="module")
def tiago_dual() -> coopik.CooperativeRobot:
    return coopik.CooperativeRobot.from_example_robot_data("tiago_dual", ["arm_left_tool_link", "arm_right_tool_link"])


def test_the_youbot_pair_is_two_robots_each_a_base_then_an_arm(youbot_pair) -> None:
    groups = joint_groups(youbot_pair)
    assert summary(groups) == [
        ("MM1", "base", "base", (0, 1, 2), ("x", "y", "θ"), "m, rad"),
        ("MM1", "arm", "arm", (3, 4, 5, 6, 7), YOUBOT_ARM, "rad"),
        ("MM2", "base", "base", (8, 9, 10), ("x", "y", "θ"), "m, rad"),
        ("MM2", "arm", "arm", (11, 12, 13, 14, 15), YOUBOT_ARM, "rad"),
    ]
    assert [g.prefix for g in groups] == ["mm1_", "mm1_", "mm2_", "mm2_"]
    assert [g.floor for g in groups] == [(0, 1), None, (8, 9), None]  # base_x, base_y
    assert [g.title for g in groups[:2]] == ["base [m, rad]", "arm [rad]"]
    assert [[g.key for g in parts] for parts in by_robot(groups)] == [["mm1", "mm1"], ["mm2", "mm2"]]


def test_the_youbot_base_rotation_joins_its_base_by_its_range_not_its_name(youbot_pair) -> None:
    # base_theta is a revolute joint bounded to [-pi, pi]: a whole turn, so the platform's heading
    lower, upper = youbot_pair.bounds
    theta = youbot_pair.joint_names.index("mm1_base_theta")
    assert upper[theta] - lower[theta] == pytest.approx(2 * 3.141592653589793)
    assert theta in joint_groups(youbot_pair)[0].indices


def test_three_youbots_are_three_robots(three_youbots) -> None:
    groups = joint_groups(three_youbots)
    assert [(g.robot, g.part) for g in groups] == [(f"MM{r}", p) for r in (1, 2, 3) for p in ("base", "arm")]
    assert [g.indices for g in groups[4:]] == [(16, 17, 18), (19, 20, 21, 22, 23)]
    assert groups[5].labels == YOUBOT_ARM
    assert_partition(groups, three_youbots.dof)


def test_tiago_dual_is_one_robot_its_torso_lift_first_then_an_arm_per_side(tiago_dual) -> None:
    groups = joint_groups(tiago_dual)
    q7 = tuple(f"q{i}" for i in range(1, 8))
    assert summary(groups) == [
        ("robot", "base", "base", (0,), ("torso_lift_joint",), "m"),
        ("robot", "arm", "arm_left", tuple(range(1, 8)), q7, "rad"),
        ("robot", "arm", "arm_right", tuple(range(8, 15)), q7, "rad"),
    ]
    assert groups[0].floor is None  # a lift, not a platform on the floor
    assert len(by_robot(groups)) == 1


@pytest.mark.parametrize(
    "base_type, coordinates", [("planar", ("x", "y", "θ")), ("floating", ("x", "y", "z", "roll", "pitch", "yaw"))]
)
def test_a_planar_or_floating_joint_is_the_base(base_type, coordinates) -> None:
    robot = coopik.CooperativeRobot.from_file(PLANAR_PAIR, ["r1_tool", "r2_tool"], xacro_args={"base_type": base_type})
    groups = joint_groups(robot)
    n = len(coordinates)
    assert summary(groups) == [
        ("R1", "base", "base", tuple(range(n)), coordinates, "m, rad"),
        ("R1", "arm", "arm", tuple(range(n, n + 3)), ("yaw", "shoulder", "elbow"), "rad"),
        ("R2", "base", "base", tuple(range(n + 3, 2 * n + 3)), coordinates, "m, rad"),
        ("R2", "arm", "arm", tuple(range(2 * n + 3, 2 * n + 6)), ("yaw", "shoulder", "elbow"), "rad"),
    ]
    assert groups[0].floor == (0, 1) and groups[2].floor == (n + 3, n + 4)


def test_a_team_is_one_robot_per_member_by_its_prefix() -> None:
    members = [
        {"model": "ur5_robot", "prefix": "left_", "base": "planar"},
        {"model": "ur5_robot", "prefix": "right_", "pose": [0.0, -1.0, 0.0]},
    ]
    team = coopik.CooperativeRobot.team(members, ["left_tool0", "right_tool0"])
    assert team_prefixes(team.spec) == ["left_", "right_"]
    groups = joint_groups(team)
    ur5 = ("shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3")
    assert summary(groups) == [
        ("LEFT", "base", "base", (0, 1, 2), ("x", "y", "θ"), "m, rad"),
        # the UR5's joints turn a whole revolution, yet they are its arm: the planar base has its own rotation
        ("LEFT", "arm", "arm", tuple(range(3, 9)), ur5, "rad"),
        ("RIGHT", "arm", "arm", tuple(range(9, 15)), ur5, "rad"),  # fixed in the world: no base
    ]


def test_a_fixed_arm_whose_first_joint_turns_freely_has_no_base() -> None:
    robot = coopik.CooperativeRobot.from_example_robot_data("ur5_robot", ["tool0"])
    lower, upper = robot.bounds
    assert upper[0] - lower[0] > 6.28  # shoulder_pan: +-2 pi
    assert [(g.part, g.indices) for g in joint_groups(robot)] == [("arm", tuple(range(6)))]


def test_mimic_followers_are_in_no_group_and_do_not_split_the_arm() -> None:
    robot = coopik.CooperativeRobot.from_file(ROOT / "tests" / "data" / "mimic_gripper.urdf", ["tip_left", "tip_right"])
    groups = joint_groups(robot)
    assert [(g.part, g.labels, g.unit) for g in groups] == [
        ("base", ("slide",), "m"),  # a sliding carriage
        ("arm", ("shoulder", "elbow", "wrist", "finger_left"), "m, rad"),
    ]
    assert_partition(groups, robot.dof)


# ---- from names only -------------------------------------------------------------------------


def test_names_only_find_repeated_prefixes_but_not_the_youbot_base(youbot_pair) -> None:
    groups = joint_groups_from_names(youbot_pair.joint_names)
    assert [(g.robot, g.part, g.indices, g.unit) for g in groups] == [
        ("MM1", "joints", tuple(range(8)), ""),
        ("MM2", "joints", tuple(range(8, 16)), ""),
    ]
    assert groups[0].labels[:4] == ("base_x", "base_y", "base_theta", "arm_joint_1")
    assert groups[0].title == "joints"


def test_names_only_recognise_a_planar_base_by_its_coordinates() -> None:
    names = ["r1_base:x", "r1_base:y", "r1_base:theta", "r1_yaw", "r2_base:x", "r2_base:y", "r2_base:theta", "r2_yaw"]
    groups = joint_groups_from_names(names)
    assert [(g.robot, g.part, g.indices, g.labels, g.floor) for g in groups] == [
        ("R1", "base", (0, 1, 2), ("x", "y", "θ"), (0, 1)),
        ("R1", "arm", (3,), ("yaw",), None),
        ("R2", "base", (4, 5, 6), ("x", "y", "θ"), (4, 5)),
        ("R2", "arm", (7,), ("yaw",), None),
    ]


def test_names_only_without_a_repeated_structure_are_one_robot(tiago_dual) -> None:
    groups = joint_groups_from_names(tiago_dual.joint_names)
    assert [(g.robot, g.prefix, g.part, g.indices) for g in groups] == [("robot", "", "joints", tuple(range(15)))]
    assert groups[0].labels[:2] == ("torso_lift", "arm_left_1")  # the shared "_joint" dropped


def test_names_only_take_the_team_prefixes_when_known() -> None:
    names = ["a_slide", "a_turn", "bb_x", "bb_y", "bb_z"]  # no repeated structure, yet two members
    groups = joint_groups_from_names(names, ["a_", "bb_"])
    assert [(g.robot, g.indices, g.labels) for g in groups] == [
        ("A", (0, 1), ("slide", "turn")),
        ("BB", (2, 3, 4), ("x", "y", "z")),
    ]
    assert team_prefixes({"team": [{"prefix": "a_"}, {"model": "youbot"}]}) == ["a_", ""]
    assert team_prefixes({"model": "youbots"}) is None and team_prefixes(None) is None


def test_names_only_of_one_robot_without_separators() -> None:
    groups = joint_groups_from_names(["j1", "j2"])
    assert [(g.robot, g.prefix, g.labels) for g in groups] == [("robot", "", ("j1", "j2"))]
    assert joint_groups_from_names([]) == []
