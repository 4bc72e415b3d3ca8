"""Tests of coopik.model.shipped: the registry of the models shipped with coopik."""

from __future__ import annotations

import numpy as np
import pytest

import coopik
from coopik.cli import commands as cli
from coopik.model.description import load_model_source
from coopik.model.shipped import DEFAULT_MODEL, SHIPPED, shipped_model, shipped_path


def test_every_shipped_model_has_its_file_under_urdf_and_loads_with_its_default_end_effectors():
    for name, model in SHIPPED.items():
        path = shipped_path(name)
        assert path.is_file() and path.name == model.file and path.parent.name == "urdf"
        robot = coopik.CooperativeRobot.load(name, model.end_effectors)
        assert robot.end_effectors == list(model.end_effectors)
        assert robot.spec["model"] == name  # saved by name, so a moved checkout still finds it
        assert coopik.CooperativeRobot.from_spec(robot.spec).joint_names == robot.joint_names


def test_the_paper_pair_is_the_default_and_youbots_loads_it(youbot_pair):
    assert DEFAULT_MODEL == "youbots" and SHIPPED["youbots"].end_effectors == ("mm1_tool", "mm2_tool")
    by_name = coopik.CooperativeRobot.load("youbots", ["mm1_tool", "mm2_tool"])
    assert by_name.joint_names == youbot_pair.joint_names
    x = youbot_pair.middle
    np.testing.assert_array_equal(by_name.positions(x), youbot_pair.positions(x))


def test_a_shipped_name_wins_over_a_file_of_that_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "youbots").write_text("not a robot")
    assert load_model_source("youbots").origin == str(shipped_path("youbots"))


def test_only_shipped_names_are_shipped_models():
    assert shipped_model("youbot") is SHIPPED["youbot"]
    assert shipped_model("tiago_dual") is None and shipped_model("youbots.urdf") is None
    assert shipped_model(None) is None


def test_the_old_youbot_names_still_import():
    from coopik.model.robot import YOUBOT_END_EFFECTORS, youbots_xacro_path
    from coopik.model.team import YOUBOT, youbot_xacro_path

    assert youbots_xacro_path() == shipped_path("youbots") and youbot_xacro_path() == shipped_path(YOUBOT)
    assert tuple(YOUBOT_END_EFFECTORS) == SHIPPED["youbots"].end_effectors


@pytest.mark.parametrize("name", list(SHIPPED))
def test_coopik_info_describes_a_shipped_model_with_its_default_end_effectors(capsys, name):
    assert cli.main(["info", name]) == 0
    out = capsys.readouterr().out
    assert f"end-effectors (master first): {', '.join(SHIPPED[name].end_effectors)}" in out
