"""Tests of coopik.model.description: finding a description, expanding xacro, building Pinocchio's model."""

from __future__ import annotations

import numpy as np
import pytest
from model_support import ARM_URDF, TWO_ARGS
from model_support import write as _write

import coopik
from coopik.exceptions import ModelError
from coopik.model.description import build_model, example_robot_data_names, load_model_source


def test_missing_file_raises_model_error_naming_the_file(tmp_path):
    path = tmp_path / "no_such_robot.urdf"
    with pytest.raises(ModelError, match="no_such_robot.urdf"):
        coopik.CooperativeRobot.from_file(path, ["tip"])


def test_xacro_with_an_undefined_property_raises_model_error_naming_file_and_property(tmp_path):
    path = _write(
        tmp_path,
        "bad.urdf.xacro",
        """\
        <?xml version="1.0"?>
        <robot name="x" xmlns:xacro="http://www.ros.org/wiki/xacro">
          <link name="base"><visual><geometry><box size="${undefined_size} 1 1"/></geometry></visual></link>
        </robot>
        """,
    )
    with pytest.raises(ModelError) as err:
        coopik.CooperativeRobot.from_file(path, ["base"])
    assert "bad.urdf.xacro" in str(err.value) and "undefined_size" in str(err.value)


def test_xacro_args_on_a_plain_urdf_raise_model_error(tmp_path):
    path = _write(tmp_path, "arm.urdf", ARM_URDF)
    with pytest.raises(ModelError, match="xacro"):
        coopik.CooperativeRobot.from_file(path, ["tip"], xacro_args={"a": "1"}, bounds={"spin": (-3, 3)})


def test_tiago_dual_from_example_robot_data_has_15_decision_variables():
    robot = coopik.CooperativeRobot.from_example_robot_data("tiago_dual", ["arm_left_tool_link", "arm_right_tool_link"])
    assert robot.dof == 15
    assert robot.n_ee == 2
    assert robot.joint_names[0] == "torso_lift_joint"
    lower, upper = robot.bounds
    assert np.all(np.isfinite(lower)) and np.all(np.isfinite(upper)) and np.all(lower < upper)
    assert robot.positions(robot.middle).shape == (1, 2, 3)


def test_unknown_example_robot_data_name_raises_model_error_listing_robots():
    with pytest.raises(ModelError, match="tiago_dual"):
        coopik.CooperativeRobot.from_example_robot_data("no_such_robot", ["tool"])


def test_declared_xacro_arguments_including_one_from_an_included_file_are_applied():
    robot = coopik.CooperativeRobot.from_file(TWO_ARGS, ["l_tip"], xacro_args={"prefix": "l_", "length": "2"})
    assert robot.joint_names == ["l_slide"]
    np.testing.assert_allclose(robot.bounds[1], [2.0])


def test_an_unknown_xacro_argument_is_a_model_error_listing_the_declared_ones():
    with pytest.raises(ModelError) as err:
        coopik.CooperativeRobot.from_file(TWO_ARGS, ["tip"], xacro_args={"prefx": "l_"})
    assert str(err.value) == f"{TWO_ARGS}: unknown xacro argument 'prefx'; the file declares: length, prefix"


def test_an_unknown_xacro_argument_of_a_file_declaring_none_says_so(tmp_path):
    path = _write(
        tmp_path, "plain.urdf.xacro", ARM_URDF.replace("<robot ", '<robot xmlns:xacro="http://www.ros.org/wiki/xacro" ')
    )
    with pytest.raises(ModelError) as err:
        coopik.model.robot.load_model_source(path, {"gui": "false"})
    assert str(err.value) == f"{path}: unknown xacro argument 'gui'; the file declares none"


@pytest.mark.parametrize("command", ["info", "urdf"])
def test_cli_with_an_unknown_xacro_argument_exits_2_with_one_line(capfd, tmp_path, command):
    from coopik.cli import commands as cli

    argv = [command, str(TWO_ARGS), "--xacro-arg", "prefx=1"] + (
        ["-o", str(tmp_path / "out.urdf")] if command == "urdf" else []
    )
    assert cli.main(argv) == 2
    out, err = capfd.readouterr()
    assert (
        err
        == f"coopik {command}: error: {TWO_ARGS}: unknown xacro argument 'prefx'; the file declares: length, prefix\n"
    )
    assert not (tmp_path / "out.urdf").exists()


def test_a_urdf_pinocchio_refuses_is_one_model_error_with_its_reason_and_no_chatter(capfd, tmp_path):
    path = _write(tmp_path, "two_roots.urdf", '<robot name="r"><link name="a"/><link name="b"/></robot>')
    with pytest.raises(ModelError) as err:
        coopik.CooperativeRobot.from_file(path, ["a"])
    assert str(err.value).startswith(f"{path}: Pinocchio could not build a model: ") and "root" in str(err.value)
    assert capfd.readouterr() == ("", "")


def test_a_model_source_keeps_the_file_folder_for_package_uris(tmp_path):
    path = _write(tmp_path, "arm.urdf", ARM_URDF)
    source = load_model_source(path, package_dirs=[tmp_path / "meshes"], bounds=["spin"])
    assert source.origin == str(path)
    assert source.package_dirs == [str(tmp_path / "meshes"), str(tmp_path.resolve())]
    assert "<robot" in source.xml
    assert build_model(source).njoints == 3  # the universe, spin and elbow


def test_example_robot_data_names_are_sorted_and_load_by_name():
    names = example_robot_data_names()
    assert names == sorted(names) and "tiago_dual" in names and "ur5_robot" in names
    source = load_model_source("ur5_robot")
    assert source.origin == "example-robot-data:ur5_robot"


def test_a_path_that_looks_like_a_file_is_not_taken_for_an_example_robot_data_name(tmp_path):
    with pytest.raises(ModelError, match="no such file"):
        load_model_source(tmp_path / "ur5_robot")
    with pytest.raises(ModelError, match="neither a file nor an example-robot-data robot"):
        load_model_source("no_such_robot_anywhere")


def test_build_model_passes_pinocchios_remarks_on_a_model_it_builds_through(capfd, tmp_path):
    # a broken visual: urdfdom says so on stderr but builds the model (coopik's checks refuse it first)
    from coopik.model.description import ModelSource

    xml = '<robot name="r"><link name="a"><visual><geometry><box size="1 1"/></geometry></visual></link></robot>'
    model = build_model(ModelSource(xml, "inline", []))
    assert model.njoints == 1
    assert "visual" in capfd.readouterr().err
    assert np.isfinite(model.lowerPositionLimit).all()


def test_ctrl_c_inside_xacros_substitution_import_is_a_ctrl_c_not_a_bad_file(monkeypatch):
    # xacro imports its substitution module lazily; a Ctrl+C there becomes, in xacro's own
    # handler, an UnboundLocalError (its exception names were never bound): still the user's Ctrl+C
    import sys
    import types

    import xacro  # noqa: F401  (loaded first: its own imports stay untouched)

    from coopik.model.description import expand_xacro
    from coopik.model.shipped import youbots_xacro_path

    interrupting = types.ModuleType("xacro.substitution_args")

    def interrupt(name):
        if name.startswith("__"):  # what a traceback's formatting asks of a module
            raise AttributeError(name)
        raise KeyboardInterrupt  # the Ctrl+C, as xacro takes its names from the module

    interrupting.__getattr__ = interrupt  # type: ignore[method-assign]
    monkeypatch.setitem(sys.modules, "xacro.substitution_args", interrupting)
    with pytest.raises(KeyboardInterrupt):
        expand_xacro(youbots_xacro_path(), {})


def test_robots_expanded_from_xacro_in_several_threads_at_once_are_each_the_serial_expansion():
    # xacro keeps a file's arguments in module globals: without one expansion at a time, most of
    # these fail with "Undefined substitution argument" (25 of 30 measured), as a Dask worker
    # running study jobs on several threads would
    from concurrent.futures import ThreadPoolExecutor

    from coopik.model.description import expand_xacro
    from coopik.model.shipped import youbots_xacro_path

    path = youbots_xacro_path()
    serial = expand_xacro(path, {})
    with ThreadPoolExecutor(6) as pool:
        texts = list(pool.map(lambda _: expand_xacro(path, {}), range(18)))
    assert all(text == serial for text in texts)
