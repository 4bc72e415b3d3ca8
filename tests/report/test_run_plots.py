"""Tests of the plots of one run as a report prints them: plain tick labels, legends beside the
data, one unit per axis, the log floor said, points counted from 0, the model's joint names,
and the per-point times of lm and hybrid labelled as what they are."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from report_support import JOINTS, assert_laid_out, fake_result

import coopik.report as report
from coopik.report.canvas import FLOOR_LABEL, LOG_FLOOR


def drawn_figures(result) -> dict:
    """The run's figures, drawn (tick labels, offsets and legend boxes exist only then)."""
    figures = report.tracking_figures(result)
    for fig in figures.values():
        FigureCanvasAgg(fig).draw()
    return figures


def precise(youbot_pair, m: int = 30):
    """A run solved to machine precision, as `coopik track precise_circle.yaml` writes: errors of
    1e-15 (and exact zeros), a height constant to 1e-13 at 0.35 m, a joint that does not move."""
    result = fake_result(m=m, algorithm="hybrid")
    result.errors = np.full((m, 2), 1e-15)
    result.errors[::7] = 0.0
    result.positions[:, :, 2] = 0.35 + 1e-13 * np.sin(np.arange(m))[:, None]
    result.x[:, 7] = 0.25 + 1e-14 * np.cos(np.arange(m))
    result.robot = lambda: youbot_pair
    return result


@pytest.fixture(scope="module")
def precise_figures(youbot_pair) -> dict:
    """``precise``'s figures, drawn once for the tests that only read them (0.7 s a drawing)."""
    return drawn_figures(precise(youbot_pair))


def overlaps(a, b) -> bool:
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


def test_no_axis_shows_an_offset_or_a_multiplier(precise_figures):
    for name, fig in precise_figures.items():
        for ax in fig.axes:
            for axis in (ax.xaxis, ax.yaxis):
                assert axis.get_major_formatter().get_offset() == "", f"{name} {ax.get_ylabel()!r}"
    # the constant height reads as 0.35 with few digits, not as 1e-13 around it
    z = precise_figures["tracking_paths.png"].axes[1]
    labels = [t.get_text() for t in z.get_yticklabels() if t.get_text()]
    assert "0.350" in labels and max(len(t) for t in labels) <= 6, labels


def test_legends_lie_beside_the_data_not_on_it(precise_figures):
    for name, fig in precise_figures.items():
        renderer = fig.canvas.get_renderer()
        data = [ax.get_window_extent(renderer) for ax in fig.axes]
        legends = [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None] + list(fig.legends)
        assert legends, name
        for legend in legends:
            box = legend.get_window_extent(renderer)
            assert not any(overlaps(box, d) for d in data), f"{name}: a legend covers a panel's data"
            assert 0 <= box.x0 and box.x1 <= fig.bbox.width, f"{name}: a legend runs off the figure"


def test_nothing_is_clipped_or_crowded(precise_figures):
    for name, fig in precise_figures.items():
        assert_laid_out(fig, name)  # fixed margins, not a constrained layout: they must hold


def test_every_axis_has_one_unit(precise_figures):
    figures = precise_figures
    for name, fig in figures.items():
        for ax in fig.axes:
            label = ax.get_ylabel()
            assert any(f"[{u}]" in label for u in ("m", "rad", "ms", "m and rad, one norm")), f"{name}: {label!r}"
            assert "[m, rad]" not in label
    paths = figures["tracking_paths.png"].axes
    assert [ax.get_xlabel() for ax in paths] == ["x [m]", "point k"]


def test_errors_drawn_at_the_log_floor_are_said_so(precise_figures):
    errors = precise_figures["tracking_errors.png"].axes[0]
    labels = [t.get_text() for t in errors.get_legend().get_texts()]
    assert FLOOR_LABEL in labels and FLOOR_LABEL == "values below 1e-12 drawn at 1e-12"
    floor = next(line for line in errors.get_lines() if line.get_label() == FLOOR_LABEL)
    assert np.all(np.asarray(floor.get_ydata()) == LOG_FLOOR)
    clear = fake_result(m=30)  # errors of 1e-4: nothing below the floor, no note
    axes = report.tracking_figures(clear)["tracking_errors.png"].axes
    assert not any(line.get_label() == FLOOR_LABEL for ax in axes for line in ax.get_lines())


def test_points_are_counted_from_zero_as_in_the_csv_files(youbot_pair):
    m = 30
    for name, fig in report.tracking_figures(precise(youbot_pair, m)).items():
        for ax in fig.axes:
            if name == "tracking_paths.png" and ax.get_xlabel() == "x [m]":
                continue
            for line in ax.get_lines():
                k = np.asarray(line.get_xdata(), dtype=float)
                if len(k) == m:
                    np.testing.assert_array_equal(k, np.arange(m), err_msg=f"{name} {line.get_label()}")


def test_joint_lines_carry_the_models_joint_names(precise_figures):
    joints = precise_figures["tracking_joints.png"]
    names = [t.get_text() for ax in joints.axes for t in ax.get_legend().get_texts()]
    assert sorted(names) == sorted(JOINTS)
    assert not any(n.startswith("q") for n in names)
    # without the robot (grouped from the names alone), the lines still carry the result's names
    joints = drawn_figures(fake_result(m=30))["tracking_joints.png"]
    names = [t.get_text() for ax in joints.axes for t in ax.get_legend().get_texts()]
    assert sorted(names) == sorted(JOINTS)


@pytest.mark.parametrize("algorithm, shared", [("hybrid", True), ("lm", True), ("sde", False)])
def test_lm_and_hybrid_times_are_labelled_as_each_point_s_share_of_its_call(algorithm, shared):
    result = fake_result(m=30, algorithm=algorithm)
    ax_time = report.tracking_figures(result)["tracking_errors.png"].axes[-1]
    assert ax_time.get_ylabel() == "time per point [ms]"
    title = ax_time.get_title(loc="left")
    assert ("cycles in the compiled loop" in title) is shared
    np.testing.assert_allclose(ax_time.get_lines()[0].get_ydata(), result.time * 1e3)  # the column as it is


def test_motion_is_drawn_in_metres_and_radians_apart_adding_up_to_the_motion_column(youbot_pair):
    result = precise(youbot_pair)
    result.x0 = result.x[0] - 0.01
    result.motion = np.linalg.norm(np.diff(np.vstack([result.x0, result.x]), axis=0), axis=1)
    axes = report.tracking_figures(result)["tracking_errors.png"].axes
    lengths, angles = (
        next(ax for ax in axes if ax.get_ylabel() == label)
        for label in ("step of the lengths [m]", "step of the angles [rad]")
    )
    m = np.asarray(lengths.get_lines()[0].get_ydata())
    rad = np.asarray(angles.get_lines()[0].get_ydata())
    np.testing.assert_allclose(np.hypot(m, rad), result.motion, rtol=1e-12)
    np.testing.assert_allclose(m[0], 0.01 * np.sqrt(4), rtol=1e-12)  # the two bases' x and y
    # without the robot, the variables' units are unknown: the one mixed norm, said to be one
    axes = report.tracking_figures(fake_result(m=30))["tracking_errors.png"].axes
    assert [ax.get_ylabel() for ax in axes].count("joint motion\n[m and rad, one norm]") == 1
