"""Tests of coopik.model.reach: end-effector frames, the joints on their chains, and how far they reach."""

from __future__ import annotations

import numpy as np
import pytest
from model_support import ARM_URDF
from model_support import write as _write

import coopik
from coopik.exceptions import CoopikError, FrameNotFound
from coopik.model.reach import checked_frames, moving_joints, reach_bound


def test_unknown_end_effector_frame_raises_frame_not_found_listing_the_frames(tmp_path):
    path = _write(tmp_path, "arm.urdf", ARM_URDF)
    with pytest.raises(FrameNotFound) as err:
        coopik.CooperativeRobot.from_file(path, ["gripper"], bounds={"spin": (-3, 3)})
    message = str(err.value)
    assert "gripper" in message
    for link in ("base", "l1", "l2", "tip"):
        assert link in message


def test_unknown_youbot_frame_is_frame_not_found_and_a_coopik_error():
    with pytest.raises(CoopikError, match="mm3_tool"):
        coopik.CooperativeRobot.load("youbots", ["mm1_tool", "mm3_tool"])


def test_frame_errors_carry_the_frame_and_the_models_frames(youbot_pair):
    model = youbot_pair.full_model
    with pytest.raises(FrameNotFound) as err:
        checked_frames(model, ["mm1_tool", "mm1_tol"], "pair")
    assert err.value.name == "mm1_tol" and "mm1_tool" in err.value.frames
    assert "did you mean mm1_tool" in str(err.value)
    with pytest.raises(FrameNotFound, match="repeat") as err:
        checked_frames(model, ["mm1_tool", "mm1_tool"], "pair")
    assert err.value.name == "mm1_tool"
    with pytest.raises(FrameNotFound, match="at least one"):
        checked_frames(model, [], "pair")
    assert checked_frames(model, "mm2_tool", "pair") == ["mm2_tool"]  # a string is one frame


def test_the_moving_joints_are_the_chains_of_the_end_effectors(youbot_pair):
    model = youbot_pair.full_model
    names = lambda ids: sorted(model.names[j] for j in ids)  # noqa: E731
    assert names(moving_joints(model, ["mm1_tool"], {})) == sorted(
        n for n in youbot_pair.joint_names if n.startswith("mm1_")
    )
    assert len(moving_joints(model, ["mm1_tool", "mm2_tool"], {})) == 16


def test_reach_bounds_every_sampled_end_effector_distance_and_is_infinite_for_a_planar_base(youbot_pair, tmp_path):
    reach = reach_bound(youbot_pair.variables, youbot_pair.frame_ids, *youbot_pair.bounds)
    np.testing.assert_array_equal(reach, youbot_pair.reach())
    P = youbot_pair.positions(youbot_pair.sample(500, 1))
    assert np.all(np.linalg.norm(P, axis=2) <= reach)
    team = coopik.CooperativeRobot.team(
        [{"model": _write(tmp_path, "arm.urdf", ARM_URDF), "base": "planar"}], ["tip"], bounds={"spin": (-3, 3)}
    )
    assert np.isinf(team.reach()).all()


def test_an_end_effector_error_is_a_coopik_error():
    assert issubclass(FrameNotFound, CoopikError)
