"""Tests of coopik.model.urdf_check: URDF checks without mesh libraries, lenient where the spec is."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pinocchio as pin
import pytest
from model_support import ARM_URDF
from model_support import write as _write

import coopik
from coopik.exceptions import BoundsError, ModelError
from coopik.model.urdf_check import check_urdf, end_effector_chains, urdf_facts


def test_malformed_xml_raises_model_error_naming_the_file(tmp_path):
    text = ARM_URDF.replace('<robot name="small_arm">', '<robot name="small_arm"')  # unclosed tag
    path = _write(tmp_path, "broken.urdf", text)
    with pytest.raises(ModelError, match="broken.urdf"):
        coopik.CooperativeRobot.from_file(path, ["tip"], bounds={"spin": (-3, 3)})


def test_joint_naming_a_missing_link_raises_model_error_naming_joint_and_link(tmp_path):
    path = _write(tmp_path, "ghost.urdf", ARM_URDF.replace('<child link="l2"/>', '<child link="ghost_link"/>'))
    with pytest.raises(ModelError) as err:
        coopik.CooperativeRobot.from_file(path, ["tip"], bounds={"spin": (-3, 3)})
    message = str(err.value)
    assert "ghost.urdf" in message and "elbow" in message and "ghost_link" in message


def test_urdf_with_an_xml_encoding_declaration_loads(tmp_path):
    text = ARM_URDF.replace('<?xml version="1.0"?>', '<?xml version="1.0" encoding="utf-8"?>')
    path = _write(tmp_path, "declared.urdf", text)
    robot = coopik.CooperativeRobot.from_file(path, ["tip"], bounds={"spin": (-3, 3)})
    assert robot.dof == 2


CENTAURO_HANDS = ["ball1_tip", "ball2_tip"]  # the tips of its two 6-DOF arms


def test_centauro_loads_although_its_wheel_joints_have_no_position_limits():
    # centauro's four wheel joints are `revolute` with <limit effort velocity> only: lower and
    # upper are optional in the URDF spec; the wheels are off the arm chains and stay locked
    with pytest.warns(UserWarning, match="j_wheel_1") as record:
        robot = coopik.CooperativeRobot.from_example_robot_data("centauro", CENTAURO_HANDS)
    assert len([w for w in record if "j_wheel" in str(w.message)]) == 1  # one warning names them all
    assert all(f"j_wheel_{i}" in str(record[0].message) for i in range(1, 5))
    assert robot.dof == 13 and robot.joint_names[0] == "torso_yaw"
    assert {f"j_wheel_{i}" for i in range(1, 5)} <= set(robot.locked_joints)
    lower, upper = robot.bounds
    assert np.all(np.isfinite(lower)) and np.all(np.isfinite(upper)) and np.all(lower < upper)
    # the positions equal Pinocchio's own FK of the file, loaded without coopik
    files = {p.stem: p for p in coopik.model.robot.example_robot_data_dir().glob("*/urdf/*.urdf")}
    model = pin.buildModelFromUrdf(str(files["centauro"]))
    data = model.createData()
    for x in (robot.middle, robot.sample(1, 3)[0]):
        pin.framesForwardKinematics(model, data, robot.full_q(x))
        expected = [data.oMf[model.getFrameId(name)].translation for name in CENTAURO_HANDS]
        np.testing.assert_allclose(robot.positions(x)[0], expected, atol=1e-12)


BRANCHED_URDF = ARM_URDF.replace(
    "</robot>",
    """\
  <link name="wheel"/>
  <joint name="wheel_joint" type="revolute">
    <parent link="base"/><child link="wheel"/>
    <origin xyz="0 0.2 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit effort="1" velocity="1"/>
  </joint>
</robot>""",
)


def test_a_joint_off_the_chain_without_lower_and_upper_is_locked_with_one_warning_naming_it(tmp_path):
    path = _write(tmp_path, "branched.urdf", BRANCHED_URDF)
    with pytest.warns(UserWarning, match="wheel_joint"):
        robot = coopik.CooperativeRobot.from_file(path, ["tip"], bounds={"spin": (-3, 3)})
    assert robot.joint_names == ["spin", "elbow"] and robot.locked_joints == ["wheel_joint"]


NO_ELBOW_LIMITS = [
    ARM_URDF.replace('<limit lower="-1" upper="1" effort="1" velocity="1"/>', limit)
    for limit in ('<limit effort="1" velocity="1"/>', '<limit upper="1" effort="1" velocity="1"/>')
]


@pytest.mark.parametrize("text", NO_ELBOW_LIMITS, ids=["no-lower-no-upper", "no-lower"])
def test_a_joint_on_an_end_effector_chain_without_lower_or_upper_is_a_bounds_error_naming_it(tmp_path, text):
    path = _write(tmp_path, "no_limits.urdf", text)
    with pytest.raises(BoundsError) as err:
        coopik.model.robot.load_model_source(path, end_effectors=["tip"], bounds=["spin"])
    message = str(err.value)
    assert message.startswith(f"{path}: ") and "'elbow' (to 'tip')" in message and "'lower'" in message
    assert "spin" not in message.split("e.g.")[0]
    # the same joint is fine with its bounds given, or with the end-effector before it
    coopik.model.robot.load_model_source(path, end_effectors=["tip"], bounds={"spin": (-3, 3), "elbow": (-0.5, 0.5)})
    with pytest.warns(UserWarning, match="elbow"):
        coopik.model.robot.load_model_source(path, end_effectors=["l1"])


@pytest.mark.parametrize("text", NO_ELBOW_LIMITS[:1])
def test_from_file_refuses_a_chain_joint_without_limits_and_takes_its_bounds(tmp_path, text):
    path = _write(tmp_path, "no_limits.urdf", text)
    with pytest.raises(BoundsError, match="'elbow' \\(to 'tip'\\)"):
        coopik.CooperativeRobot.from_file(path, ["tip"], bounds={"spin": (-3, 3)})
    robot = coopik.CooperativeRobot.from_file(path, ["tip"], bounds={"spin": (-3, 3), "elbow": (-0.5, 0.5)})
    np.testing.assert_allclose(robot.bounds[1], [3.0, 0.5])


def test_a_joint_without_effort_stays_an_error_naming_the_joint(tmp_path):
    # the URDF spec requires effort and velocity (Pinocchio's parser refuses the file without them)
    path = _write(tmp_path, "no_effort.urdf", ARM_URDF.replace('effort="1" ', ""))
    with pytest.raises(ModelError) as err:
        coopik.CooperativeRobot.from_file(path, ["tip"], bounds={"spin": (-3, 3)})
    assert "no_effort.urdf" in str(err.value) and "elbow" in str(err.value) and "effort" in str(err.value)


def _truncated_real_urdf(tmp_path):
    files = {p.stem: p for p in coopik.model.robot.example_robot_data_dir().glob("*/urdf/*.urdf")}
    text = files["ur5_robot"].read_text()
    return _write(tmp_path, "ur5_truncated.urdf", text[: len(text) // 2])


def _not_xml(tmp_path):
    return _write(tmp_path, "notes.urdf", "This robot has two arms and four wheels.\n")


@pytest.mark.parametrize("make", [_truncated_real_urdf, _not_xml])
def test_a_truncated_or_non_xml_urdf_is_one_model_error_naming_the_file_and_no_chatter(capfd, tmp_path, make):
    path = make(tmp_path)
    with pytest.raises(ModelError) as err:
        coopik.CooperativeRobot.from_file(path, ["tool0"])
    message = str(err.value)
    assert message.startswith(f"{path}: not well-formed XML: ") and "line" in message and "\n" not in message
    assert capfd.readouterr() == ("", "")


@pytest.mark.parametrize("make", [_truncated_real_urdf, _not_xml])
def test_cli_info_on_a_truncated_or_non_xml_urdf_exits_2_with_exactly_one_line(capfd, tmp_path, make):
    from coopik.cli import commands as cli

    path = make(tmp_path)
    for argv in (["info", str(path)], ["info", str(path), "--end-effectors", "tool0"]):
        assert cli.main(argv) == 2
        out, err = capfd.readouterr()
        assert out == "" and err.count("\n") == 1, err
        assert err.startswith(f"coopik info: error: {path}: not well-formed XML: ")


PROBLEMS = [
    ('<robot name="small_arm">', "<robot>", "The <robot> tag misses a 'name' attribute"),
    ('<link name="l1"/>', "<link/>", "The <link> tag misses a 'name' attribute"),
    ('type="revolute"', 'type="hinge"', "joint 'elbow': The <joint> tag misses a 'type' attribute"),
    ('<parent link="l1"/>', "", "joint 'elbow': The <parent> of a <joint> is missing"),
    ('<limit lower="-1" upper="1" effort="1" velocity="1"/>', "", "joint 'elbow': The <limit> of a (prismatic"),
    ('velocity="1"', "", "joint 'elbow': Tag <limit> of joint is missing attribute 'velocity'"),
    ('lower="-1"', 'lower="low"', "joint 'elbow': <limit> attribute 'lower' is not a number: 'low'"),
    (
        '<origin xyz="0.3 0 0"',
        '<origin xyz="0.3 0"',
        "joint 'tool_mount': <origin> attribute 'xyz' must be 3 number(s)",
    ),
    ('<axis xyz="0 1 0"/>', '<axis xyz="0 1"/>', "joint 'elbow': <axis> attribute 'xyz' must be 3 number(s)"),
    ('<link name="tip"/>', '<link name="tip"><visual/></link>', "link 'tip': <geometry> is missing"),
    ('<link name="tip"/>', '<link name="tip"><visual><geometry/></visual></link>', "link 'tip': One of <sphere>"),
    (
        '<link name="tip"/>',
        '<link name="tip"><collision><geometry><cylinder radius="1"/></geometry></collision></link>',
        "link 'tip': <cylinder> is missing attribute 'length'",
    ),
    (
        '<link name="tip"/>',
        '<link name="tip"><visual><geometry><cone/></geometry></visual></link>',
        "link 'tip': <geometry> holds <cone>",
    ),
]


@pytest.mark.parametrize("old, new, problem", PROBLEMS, ids=[p[2][:40] for p in PROBLEMS])
def test_each_problem_is_named_with_its_element_in_one_model_error(old, new, problem):
    assert old in ARM_URDF
    with pytest.raises(ModelError) as err:
        check_urdf(ARM_URDF.replace(old, new, 1), "arm.urdf", ["tip"], ["spin"])
    message = str(err.value)
    assert message.startswith("arm.urdf: the URDF has 1 problem(s): ") and problem in message, message
    assert "\n" not in message


def test_more_than_five_problems_are_counted_and_the_first_five_listed():
    text = ARM_URDF.replace('effort="1" velocity="1"', "").replace("<link name=", "<link nome=")
    with pytest.raises(ModelError) as err:
        check_urdf(text, "arm.urdf")
    message = str(err.value)
    assert message.startswith("arm.urdf: the URDF has 6 problem(s): ") and message.endswith("; ...")
    assert message.count("misses a 'name'") == 4 and "'effort'" in message and "'velocity'" not in message


def test_a_file_that_is_not_a_urdf_names_its_root_element():
    with pytest.raises(ModelError, match="not a URDF: the root element is <sdf>, not <robot>"):
        check_urdf("<sdf/>", "model.sdf")


def test_the_facts_of_a_text_are_cached_and_give_the_chains():
    facts = urdf_facts(ARM_URDF)
    assert urdf_facts(ARM_URDF) is facts
    assert facts.links == {"base", "l1", "l2", "tip"}
    assert [name for name, _, _ in facts.joints] == ["spin", "elbow", "tool_mount"]
    assert end_effector_chains(facts, ["tip"]) == {"tool_mount": "tip", "elbow": "tip", "spin": "tip"}
    assert end_effector_chains(facts, ["elbow"]) == {"elbow": "elbow", "spin": "elbow"}  # a joint frame
    assert end_effector_chains(facts, ["nowhere"]) == {}


def test_every_shipped_and_example_robot_data_model_that_pinocchio_builds_passes(capfd):
    from coopik.model.description import example_robot_data_files, expand_xacro
    from coopik.model.shipped import SHIPPED, shipped_path

    texts = {name: expand_xacro(shipped_path(name), {}) for name in SHIPPED}
    texts |= {name: f.read_text() for name, f in example_robot_data_files().items()}
    for name, xml in texts.items():
        try:
            pin.buildModelFromXML(xml)
        except Exception:  # noqa: BLE001  (not a model Pinocchio builds: not for this test)
            continue
        facts = urdf_facts(xml)
        if isinstance(facts, str) or facts.problems:
            assert name in ("ur3",), (name, facts if isinstance(facts, str) else facts.problems)
    capfd.readouterr()


def test_loading_and_checking_a_model_imports_no_mesh_library():
    probe = (
        "import sys; import coopik.model.description as d; d.load_model_source('youbots'); "
        "print(sorted(m for m in ('trimesh', 'yourdfpy') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
