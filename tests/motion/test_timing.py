"""Tests of coopik.motion.timing, coopik.motion.limits and coopik.motion.trajectory: retime within the limits, motion.csv.

The paper's circle (200 points, hybrid) is timed three ways, each with another limit binding:
the master's speed capped at 0.1 m/s; the bases' velocities low; every acceleration low. So
each kind of limit is shown both to be reached and to be kept. TOPP-RA keeps the acceleration
limits at its gridpoints; between them the constant path acceleration lets a joint's
acceleration drift a little past its bound (measured: under 1e-5 relative on this path), hence
the looser acceleration tolerance ACC_TOL.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import coopik
from coopik import paper
from coopik.exceptions import InputError, ModelError
from coopik.motion.limits import DEFAULT_ACCELERATION, joint_limits
from coopik.motion.timing import STANDING
from coopik.motion.trajectory import OBJECT_SPEED, TimedMotion, motion_columns

CAP = 0.1  # [m/s] the master's speed cap
VEL_TOL = 1e-3  # relative: finite-difference velocities against their limits (the brief's)
ACC_TOL = 1e-2  # relative: second differences against the acceleration limits (see the module's notes)
SLOW_BASE = {f"mm{i}_base_{a}": 0.05 for i in (1, 2) for a in "xy"}  # [m/s] low enough to bind on the circle
SLOW_ACCELERATION = 0.1  # [m/s^2 or rad/s^2] every joint's, low enough to bind
TIMED = ["capped", "slow_bases", "slow_accelerations"]


@pytest.fixture(scope="module")
def circle(youbot_pair):
    """The paper's circle tracked with hybrid: 200 solved points."""
    return coopik.track_path(youbot_pair, coopik.paths.circular(200), paper.RELATIVE, paper.x0(1), progress=False)


@pytest.fixture(scope="module")
def capped(circle):
    """The circle timed with the master's speed at most CAP."""
    return coopik.retime(circle, object_speed=CAP)


@pytest.fixture(scope="module")
def slow_bases(circle):
    """The circle timed without a cap, its bases' x and y at most 0.05 m/s."""
    return coopik.retime(circle, velocity=SLOW_BASE)


@pytest.fixture(scope="module")
def slow_accelerations(circle):
    """The circle timed without a cap, every acceleration at most SLOW_ACCELERATION."""
    return coopik.retime(circle, acceleration=SLOW_ACCELERATION)


def _finite_differences(motion: TimedMotion) -> tuple[np.ndarray, np.ndarray]:
    """Velocities and accelerations of the sampled positions by first and second differences."""
    dt = np.diff(motion.t)
    velocity = np.diff(motion.q, axis=0) / dt[:, None]
    acceleration = np.diff(velocity, axis=0) / (0.5 * (dt[1:] + dt[:-1]))[:, None]
    return velocity, acceleration


def _velocity_lower_bound(result, motion: TimedMotion, speed: float | None) -> float:
    """[s] no motion can be faster: per segment, the slowest joint at its limit, or the master at the cap."""
    joints = (np.abs(np.diff(result.x, axis=0)) / motion.limits.velocity).max(axis=1)
    if speed is None:
        return float(joints.sum())
    length = np.linalg.norm(np.diff(result.positions[:, 0], axis=0), axis=1)
    return float(np.maximum(joints, length / speed).sum())


@pytest.mark.parametrize("which", TIMED)
def test_the_motion_passes_through_every_solved_point_within_1e_9(request, circle, which):
    motion = request.getfixturevalue(which)
    at = np.searchsorted(motion.t, motion.point_times)
    assert np.array_equal(motion.t[at], motion.point_times)  # every point's time is a sample
    assert np.abs(motion.q[at] - circle.x).max() <= 1e-9
    assert motion.t[0] == 0.0 and motion.t[-1] == motion.duration == motion.point_times[-1]
    assert np.all(np.diff(motion.t) > 0) and np.all(np.diff(motion.point_times) > 0)


@pytest.mark.parametrize("which", TIMED)
def test_finite_difference_velocities_stay_within_the_velocity_limits(request, which):
    motion = request.getfixturevalue(which)
    velocity, _ = _finite_differences(motion)
    assert np.all(np.abs(velocity) <= motion.limits.velocity * (1 + VEL_TOL))
    assert np.all(np.abs(motion.qd) <= motion.limits.velocity * (1 + VEL_TOL))


def test_slowed_bases_reach_their_velocity_limit_and_are_named_as_limiting(slow_bases):
    velocity, _ = _finite_differences(slow_bases)
    bases = [slow_bases.joint_names.index(n) for n in SLOW_BASE]
    assert np.abs(velocity[:, bases]).max() >= 0.99 * 0.05  # the limit binds: the test above could fail
    assert any(name.endswith("_base_x.velocity") or name.endswith("_base_y.velocity") for name in slow_bases.limiting)


@pytest.mark.parametrize("which", TIMED)
def test_accelerations_stay_within_the_acceleration_limits_within_one_percent(request, which):
    motion = request.getfixturevalue(which)
    _, acceleration = _finite_differences(motion)
    ratio = np.abs(acceleration) / motion.limits.acceleration
    assert ratio.max() <= 1 + ACC_TOL
    assert np.abs(motion.qdd / motion.limits.acceleration).max() <= 1 + ACC_TOL


def test_low_accelerations_are_reached_and_named_as_limiting(slow_accelerations):
    _, acceleration = _finite_differences(slow_accelerations)
    assert np.abs(acceleration).max() >= 0.99 * SLOW_ACCELERATION  # the bound binds: the test above could fail
    assert all(name.endswith(".acceleration") for name in slow_accelerations.limiting)


def test_the_master_keeps_within_the_speed_cap_and_reaches_it(youbot_pair, capped):
    master = youbot_pair.positions(capped.q)[:, 0]
    speed = np.linalg.norm(np.diff(master, axis=0), axis=1) / np.diff(capped.t)
    assert speed.max() <= CAP * (1 + VEL_TOL)
    assert np.median(speed) >= 0.99 * CAP  # the cap is what limits this path
    assert set(capped.limiting) == {OBJECT_SPEED}


@pytest.mark.parametrize("which, speed", [("capped", CAP), ("slow_bases", None), ("slow_accelerations", None)])
def test_the_duration_is_at_most_one_and_a_half_times_the_velocity_only_lower_bound(request, circle, which, speed):
    motion = request.getfixturevalue(which)
    bound = _velocity_lower_bound(circle, motion, speed)
    assert bound <= motion.duration
    if which != "slow_accelerations":  # low accelerations make it much slower than the speeds alone
        assert motion.duration <= 1.5 * bound


def test_samples_come_at_the_rate_between_the_solved_points(capped):
    gaps = np.diff(capped.t)
    # no gap longer than a tick at the default 100 Hz (a tick within 1 us of a point gives way to it)
    assert gaps.max() <= 1 / 100 + 1e-6
    assert capped.t.size >= capped.duration * 100


def test_motion_csv_reads_back_exactly_with_a_column_per_joint_and_kind(capped, tmp_path):
    path = capped.write_csv(tmp_path / "motion.csv")
    header = path.read_text().splitlines()[0].split(",")
    assert header == motion_columns(capped.joint_names)
    assert header[:4] == ["t", "mm1_base_x", "mm1_base_x.velocity", "mm1_base_x.acceleration"]
    back = TimedMotion.read_csv(path)
    assert back.joint_names == capped.joint_names
    for name in ("t", "q", "qd", "qdd"):
        assert np.array_equal(getattr(back, name), getattr(capped, name)), name


def test_a_partial_run_is_refused(circle):
    partial = replace(circle)
    partial.keep_first(50)
    with pytest.raises(InputError, match="50 of its 200 points"):
        coopik.retime(partial)


def test_a_path_of_zero_length_is_refused(circle):
    still = replace(circle, x=np.repeat(circle.x[:1], circle.n_points, axis=0))
    with pytest.raises(InputError, match="zero length"):
        coopik.retime(still)


def test_a_repeated_point_is_passed_once_and_its_segment_stands(circle):
    x = circle.x[:20].copy()
    x[10] = x[9]
    result = replace(circle, path=circle.path[:20], x=x, positions=circle.positions[:20])
    motion = coopik.retime(result)
    assert motion.point_times[10] == motion.point_times[9]
    assert motion.limiting[9] == STANDING and STANDING not in motion.limiting[:9]


@pytest.mark.parametrize(
    "options, name",
    [
        ({"velocity": {"mm1_wheel": 1.0}}, "mm1_wheel"),
        ({"acceleration": {"mm1_base_x": -1.0}}, "mm1_base_x"),
        ({"acceleration": float("inf")}, "default"),
        ({"object_speed": 0.0}, "object_speed"),
        ({"rate": -5.0}, "rate"),
    ],
)
def test_bad_limits_are_input_errors_naming_what_is_wrong(circle, options, name):
    with pytest.raises(InputError) as err:
        coopik.retime(circle, **options)
    assert err.value.name == name


def test_the_model_gives_velocity_limits_and_the_defaults_the_accelerations(youbot_pair):
    limits = joint_limits(youbot_pair, acceleration={"default": 3.0, "mm2_arm_joint_5": 0.5})
    names = youbot_pair.joint_names
    assert limits.velocity[names.index("mm1_base_x")] == 0.8  # urdf/youbot.xacro's <limit velocity>
    assert limits.velocity[names.index("mm1_arm_joint_2")] == 1.5
    assert set(limits.velocity_source) == {"model"}
    assert limits.acceleration[names.index("mm2_arm_joint_5")] == 0.5
    assert np.all(np.delete(limits.acceleration, names.index("mm2_arm_joint_5")) == 3.0)
    assert np.all(joint_limits(youbot_pair).acceleration == DEFAULT_ACCELERATION)


def test_a_team_base_without_model_limits_takes_the_team_settings():
    robot = coopik.CooperativeRobot.team(
        [{"model": "youbot", "prefix": "a_", "base": "planar", "base_velocity": (0.3, 0.6)}], ["a_tool"]
    )
    limits = joint_limits(robot)
    by_name = dict(zip(robot.joint_names, zip(limits.velocity, limits.acceleration, limits.velocity_source)))
    assert by_name["a_base:x"] == (0.3, 1.0, "team base")  # given speed, default linear acceleration
    assert by_name["a_base:theta"] == (0.6, 2.0, "team base")
    assert by_name["a_base_x"][0] == 0.8 and by_name["a_base_x"][2] == "model"  # the youBot's own joint
    # the record of a team with the default limits is the record it had before they existed
    assert "base_velocity" in robot.spec["team"][0] and "base_acceleration" not in robot.spec["team"][0]


@pytest.mark.parametrize(
    "member, message",
    [
        ({"base": "planar", "base_velocity": (0.3, 0.0)}, "2 positive numbers"),
        ({"base": "fixed", "base_acceleration": (1.0, 1.0)}, "base is fixed"),
    ],
)
def test_team_base_limits_must_be_positive_and_need_a_mobile_base(member, message):
    from coopik.model.team import TeamMember

    with pytest.raises(ModelError, match=message):
        TeamMember("youbot", "a_", **member)
