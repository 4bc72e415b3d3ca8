"""Tests of coopik.report, module by module: markdown cells, names and order, the tables beside the
paper's, the study's figures, the study's report and the plots of one run.

The figures are checked on the Figure objects the modules save (panels, titles, legends), and
that every file is a PNG; the joint figures by the model's joint groups (the youBot pair) and by
the fallback from names alone.
"""

from __future__ import annotations

import types
from pathlib import Path

import numpy as np
import pytest
from report_support import JOINTS, assert_laid_out, fake_result

import coopik.report as report
from coopik import paper
from coopik.exceptions import InputError, ResultsError
from coopik.model.joint_groups import joint_groups
from coopik.report import markdown, run_plots, study_figures, style
from coopik.report.joint_panels import groups_of

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
PATHS = ("sinusoidal", "rose")
YOUBOT_ARM = ("q1", "q2", "q3", "q4", "q5")


@pytest.fixture(scope="module")
def results() -> dict:
    """Part 1 with two algorithms on two paths: SDE at RMS 7.0e-5, CFPSO at 3.0e-2."""
    return {
        a: {p: fake_result(rms=r, algorithm=a, seed=i) for i, p in enumerate(PATHS)}
        for a, r in (("sde", 7.0e-5), ("cfpso", 3.0e-2))
    }


@pytest.fixture(scope="module")
def runs() -> dict:
    return {p: [fake_result(m=15, seed=i) for i in range(3)] for p in PATHS}


@pytest.fixture
def drawn(monkeypatch) -> list:
    """The (Figure, file) pairs the figure modules save, in order (they are still written)."""
    figures = []
    for module in (study_figures, run_plots):
        save = module.save_figure

        def record(fig, file, dpi, save=save):
            figures.append((fig, Path(file)))
            return save(fig, file, dpi)

        monkeypatch.setattr(module, "save_figure", record)
    return figures


@pytest.fixture
def unwritten(monkeypatch) -> list:
    """The (Figure, file) pairs the figure modules would save, in order, none of them written:
    for the tests that read the figures alone (saving one draws it, about 0.15 s at dpi 30)."""
    figures = []
    for module in (study_figures, run_plots):

        def record(fig, file, dpi):
            figures.append((fig, Path(file)))
            return Path(file)

        monkeypatch.setattr(module, "save_figure", record)
    return figures


def legend_labels(ax) -> list[str]:
    legend = ax.get_legend()
    return [t.get_text() for t in legend.get_texts()] if legend is not None else []


# ---- markdown --------------------------------------------------------------------------------


def test_markdown_cells_show_a_dash_for_what_is_missing() -> None:
    assert markdown.scientific(6.8059e-5) == "6.8059e-05"
    assert markdown.number(0.10331, ".3f") == "0.103" and markdown.number(2.0) == "2"
    for value in (None, float("nan"), float("inf")):
        assert markdown.scientific(value) == markdown.DASH == markdown.number(value)


def test_markdown_table_aligns_the_first_column_left_and_the_others_right() -> None:
    text = markdown.table(["a", "b", "c"], [["x", "1", "2"]])
    assert text.splitlines() == ["| a | b | c |", "|---|--:|--:|", "| x | 1 | 2 |"]
    assert markdown.table(["a"], [], [":-:"]).splitlines()[1] == "|:-:|"


# ---- style -----------------------------------------------------------------------------------


def test_the_papers_algorithms_and_paths_come_first_in_the_papers_order() -> None:
    assert style.ordered(["rose", "mine", "sinusoidal", "rose"], paper.PATHS) == ["sinusoidal", "rose", "mine"]
    assert style.algorithms_of({"de": {}, "sde": {}, "cfpso": {}}) == ["cfpso", "sde", "de"]
    assert style.paths_of({"sde": {"rose": 1}, "de": {"mine": 1, "circular": 1}}) == ["circular", "rose", "mine"]
    assert style.path_label("trapezoidal") == "3 trapezoidal" and style.path_label("mine") == "mine"
    assert style.algorithm_label("sde") == "SDE" and style.algorithm_label("new") == "NEW"
    assert style.algorithm_color("sde") == "tab:blue" and style.algorithm_color("new", 3) == "C3"
    assert style.ee_color(0) == style.ee_color(4)


# ---- tables ----------------------------------------------------------------------------------


def test_paper_constants_are_the_papers() -> None:
    assert paper.TABLE2["sinusoidal"]["sde"] == (6.8059e-5, 6.8210e-5)
    assert paper.TABLE2["rose"]["kabc"] == (2.5669e-3, 2.0876e-3)
    assert paper.TIME == {"sde": 1.5828, "kabc": 3.2938, "fpa": 4.4768, "cfpso": 4.9043}
    assert paper.MOTION["cfpso"] == 1.6296
    assert set(paper.TABLE2) == set(paper.PATHS)


def test_table2_puts_ours_beside_the_papers(results) -> None:
    text = report.table2(results)
    rms_lines = [line for line in text.splitlines() if "| e1 |" in line or "| e2 |" in line]
    assert len(rms_lines) == 4  # 2 paths x (e1, e2)
    header = next(line for line in text.splitlines() if line.startswith("| trajectory | error"))
    # the paper's column order: CFPSO before SDE, each ours then the paper's
    assert (
        header.index("CFPSO ours") < header.index("CFPSO paper") < header.index("SDE ours") < header.index("SDE paper")
    )
    assert "FPA" not in header and "KABC" not in header  # not run, no empty columns
    sinus_e1 = next(line for line in rms_lines if "1 sinusoidal" in line)
    assert "7.0000e-05" in sinus_e1 and "6.8059e-05" in sinus_e1  # ours and the paper's SDE
    assert "3.0000e-02" in sinus_e1 and "4.9927e-02" in sinus_e1  # ours and the paper's CFPSO
    assert "4 rose" in text and "6.5240e-05" in text  # the paper's SDE e2 on the rose


def test_motion_time_table_has_the_speed_up(results) -> None:
    text = report.motion_time_table(results)
    sde = next(line for line in text.splitlines() if line.startswith("| SDE"))
    cells = [c.strip() for c in sde.strip("|").split("|")]
    mean_time = np.mean(np.concatenate([r.time for r in results["sde"].values()]))
    assert cells[4] == "1.5828" and cells[2] == "0.1033"  # the paper's time and motion
    assert float(cells[3]) == pytest.approx(mean_time, rel=1e-3)
    assert cells[5] == f"{1.5828 / mean_time:.0f}×"
    assert cells[6] == "1.00" and cells[7] == "1.00"  # relative to SDE
    cfpso = next(line for line in text.splitlines() if line.startswith("| CFPSO"))
    assert "4.9043" in cfpso and "3.10" in cfpso  # the paper's CFPSO / SDE time ratio


def test_table2_handles_algorithms_outside_the_paper() -> None:
    results = {"de": {"circular": fake_result(rms=2e-4, algorithm="de")}}
    rms = report.rms_table(results)
    assert "| DE ours |" in rms and "DE paper" not in rms and "2.0000e-04" in rms
    assert "| DE |" in report.motion_time_table(results)  # no paper values, no SDE to compare with


def test_part2_table_summarises_the_runs(runs) -> None:
    text = report.part2_table(runs)
    assert "| 1 sinusoidal | 3 |" in text and "| 4 rose | 3 |" in text
    assert "0/45" in text  # no point missed, 3 runs x 15 points


def test_jumps_count_the_points_where_a_joint_moves_more_than_the_jump_step() -> None:
    result = fake_result(m=6)
    result.x = np.zeros((6, 16))
    result.x[3:, 4] = 2 * report.JUMP_STEP  # one jump, at k = 4
    text = report.tolerance_table({"sde": {"rose": result}})
    assert "| 4 rose | 6/6 (400, 1) |" in text


# ---- study figures ---------------------------------------------------------------------------


def assert_png(file: Path) -> None:
    assert file.is_file() and file.stat().st_size > 1000
    assert file.read_bytes()[:8] == PNG_MAGIC


@pytest.mark.parametrize("plot", [report.plot_position_error, report.plot_motion_error, report.plot_time])
def test_box_plots_write_png(plot, results, tmp_path: Path) -> None:
    assert_png(plot(results, tmp_path / "box.png"))


@pytest.mark.parametrize("plot", [report.plot_paths_xy, report.plot_paths_3d, report.plot_joints])
def test_path_and_joint_plots_write_png(plot, results, tmp_path: Path) -> None:
    assert_png(plot(results["sde"], tmp_path / "sub" / "fig.png"))  # creates the folder


def test_box_plots_have_a_panel_per_path_and_a_box_per_algorithm(results, tmp_path: Path, unwritten) -> None:
    report.plot_time(results, tmp_path / "time.png")
    ((fig, _),) = unwritten
    assert [ax.get_title() for ax in fig.axes] == ["path 1 sinusoidal", "path 4 rose"]
    assert [t.get_text() for t in fig.axes[0].get_xticklabels()] == ["CFPSO", "SDE"]


def test_joint_plots_by_the_models_groups_have_a_row_per_part(results, youbot_pair, tmp_path: Path, unwritten) -> None:
    groups = joint_groups(youbot_pair)
    report.plot_joints(results["cfpso"], tmp_path / "mm2.png", robot=1, groups=groups)
    ((fig, _),) = unwritten
    assert len(fig.axes) == 2 * len(PATHS)  # base and arm rows, a column per path
    assert [ax.get_ylabel() for ax in fig.axes if ax.get_ylabel()] == ["base [m, rad]", "arm [rad]"]
    assert fig.get_suptitle() == "Joint motion of MM2"
    last_base, last_arm = fig.axes[-2:]  # the legends sit in the last column (axes: column by column)
    assert legend_labels(last_base) == ["x", "y", "θ"] and legend_labels(last_arm) == list(YOUBOT_ARM)
    np.testing.assert_array_equal(fig.axes[0].get_lines()[0].get_ydata(), results["cfpso"]["sinusoidal"].x[:, 8])


def test_joint_plots_from_names_alone_have_one_row_per_robot(results, tmp_path: Path, unwritten) -> None:
    report.plot_joints(results["sde"], tmp_path / "mm1.png")
    ((fig, _),) = unwritten
    assert len(fig.axes) == len(PATHS) and fig.axes[0].get_ylabel() == "joints"
    assert fig.get_suptitle() == "Joint motion of MM1"
    assert len(fig.axes[0].get_lines()) == 8


def test_paths_3d_draw_the_platforms_of_the_bases_that_have_x_and_y(results, youbot_pair, tmp_path, unwritten) -> None:
    report.plot_paths_3d(results["sde"], tmp_path / "a.png", groups=joint_groups(youbot_pair))
    report.plot_paths_3d(results["sde"], tmp_path / "b.png")  # names alone: no base known
    (with_model, _), (names_only, _) = unwritten
    assert legend_labels(with_model.axes[0]) == ["mm1_tool", "mm2_tool", "MM1 platform", "MM2 platform"]
    platform = [line for line in with_model.axes[0].get_lines() if line.get_label() == "MM2 platform"][0]
    np.testing.assert_array_equal(platform.get_data_3d()[1], results["sde"]["sinusoidal"].x[:, 9])  # mm2_base_y
    assert legend_labels(names_only.axes[0]) == ["mm1_tool", "mm2_tool"]


def test_runs_overlay_has_a_column_per_joint_group(runs, youbot_pair, tmp_path: Path, drawn) -> None:
    assert_png(report.plot_runs_overlay(runs, tmp_path / "overlay.png", groups=joint_groups(youbot_pair)))
    ((fig, _),) = drawn
    titles = [ax.get_title() for ax in fig.axes[:4]]
    assert titles == ["MM1 base [m, rad]", "MM1 arm [rad]", "MM2 base [m, rad]", "MM2 arm [rad]"]
    assert len(fig.axes) == 4 * len(PATHS)
    assert len(fig.axes[1].get_lines()) == 3 * 5  # three runs of five arm joints


def test_runs_overlay_writes_png(runs, tmp_path: Path) -> None:
    assert_png(report.plot_runs_overlay(runs, tmp_path / "overlay.png"))


# ---- the study's report ----------------------------------------------------------------------


STUDY_FILES = {
    "table2.md",
    "part2_runs.md",
    "fig06_position_error.png",
    "fig07_motion_error.png",
    "fig08_time_per_point.png",
    "fig09_paths_xy_sde.png",
    "fig10_paths_3d_sde.png",
    "fig11_joints_mm1_sde.png",
    "fig12_joints_mm2_sde.png",
    "fig11_joints_mm1_cfpso.png",
    "fig12_joints_mm2_cfpso.png",
    "fig13_runs_overlay_sde.png",
}


def test_write_report_writes_every_table_and_figure(results, runs, tmp_path: Path) -> None:
    written = report.write_report(tmp_path, results, runs, dpi=30)
    assert {f.name for f in written} == STUDY_FILES == {f.name for f in tmp_path.iterdir()}
    assert "6.8059e-05" in (tmp_path / "table2.md").read_text()
    assert "| 1 sinusoidal | 3 |" in (tmp_path / "part2_runs.md").read_text()


def test_the_study_figures_margins_hold_their_labels_titles_and_legends(
    results, runs, youbot_pair, tmp_path, unwritten
):
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    report.write_report(tmp_path, results, runs, groups=joint_groups(youbot_pair))
    assert len(unwritten) == 10
    for fig, file in unwritten:
        fig.set_dpi(30)  # as the tests write them: the layout is in inches, the text in points
        FigureCanvasAgg(fig).draw()
        assert_laid_out(fig, file.name)


def test_write_report_names_the_joint_figures_after_the_groups(results, tmp_path: Path) -> None:
    one = {"sde": {"rose": fake_result()}}
    one["sde"]["rose"].joint_names = [f"j{i}" for i in range(16)]  # one robot without a prefix
    names = {f.name for f in report.write_report(tmp_path, one, dpi=30)}
    assert "fig11_joints_robot1_sde.png" in names and not any(n.startswith("fig12") for n in names)
    assert "part2_runs.md" not in names and "fig13_runs_overlay_sde.png" not in names


def test_write_report_finds_the_groups_once_from_the_results_robot(results, youbot_pair, tmp_path, unwritten) -> None:
    calls = []

    def robot():
        calls.append(1)
        return youbot_pair

    with_robot = {"sde": {p: types.SimpleNamespace(**vars(r), robot=robot) for p, r in results["sde"].items()}}
    report.write_report(tmp_path, with_robot, dpi=30)
    assert len(calls) == 1
    joints = [fig for fig, file in unwritten if file.name == "fig11_joints_mm1_sde.png"][0]
    assert [ax.get_ylabel() for ax in joints.axes if ax.get_ylabel()] == ["base [m, rad]", "arm [rad]"]


# ---- joint panels ----------------------------------------------------------------------------


def test_groups_of_a_result_prefer_the_given_then_its_robot_then_its_names(youbot_pair) -> None:
    result = fake_result()
    by_names = groups_of(result)
    assert [g.part for g in by_names] == ["joints", "joints"]
    model = joint_groups(youbot_pair)
    assert groups_of(result, model[:1]) == model[:1]
    result.robot = lambda: youbot_pair
    assert groups_of(result) == model

    def unrecorded():
        raise ResultsError("this result does not record its robot model")

    result.robot = unrecorded
    assert groups_of(result) == by_names
    result.robot = lambda: youbot_pair
    result.joint_names = [f"other_{n}" for n in JOINTS]  # not the robot's variables: the names decide
    assert [g.part for g in groups_of(result)] == ["joints"]


# ---- the plots of one run --------------------------------------------------------------------


def test_plot_tracking_writes_three_pngs(tmp_path: Path) -> None:
    # (its speed is a benchmark matter, not a test: wall-clock asserts are flaky on a loaded machine)
    files = report.plot_tracking(fake_result(m=200), tmp_path)
    assert [f.name for f in files] == ["tracking_paths.png", "tracking_errors.png", "tracking_joints.png"]
    for f in files:
        assert_png(f)


def test_plot_tracking_of_a_partial_run(tmp_path: Path) -> None:
    result = fake_result(m=10)
    for name in ("x", "errors", "positions", "motion", "time", "generations", "found"):
        setattr(result, name, getattr(result, name)[:4])  # 4 of 10 points solved
    for f in report.plot_tracking(result, tmp_path):
        assert_png(f)


def test_tracking_figures_are_built_without_writing(youbot_pair, tmp_path: Path) -> None:
    figures = report.tracking_figures(fake_result(), groups=joint_groups(youbot_pair))
    assert list(figures) == list(run_plots.TRACKING_FILES)
    joints = figures["tracking_joints.png"]
    assert [ax.get_title() for ax in joints.axes if ax.get_title()] == ["MM1", "MM2"]
    # x, y [m] and theta [rad] of each base apart: one unit per axis
    assert [ax.get_ylabel() for ax in joints.axes] == ["base [m]", "base [rad]", "arm [rad]"] * 2
    assert sum(len(ax.get_lines()) for ax in joints.axes) == 16  # every joint once
    assert figures["tracking_errors.png"].get_suptitle() == "SDE: error, motion and time per point"
    assert not any(tmp_path.iterdir())


def test_tracking_figures_ring_the_points_a_restart_or_a_global_search_solved() -> None:
    result = fake_result(m=6, algorithm="hybrid")
    result.phase = np.array(["local", "restart", "local", "global", "global", "local"])
    ax = report.tracking_figures(result)["tracking_errors.png"].axes[0]
    assert {"restart (1)", "global search (2)", "tolerance"} <= set(legend_labels(ax))
    result.phase = np.array(["global"] * 6)  # a population algorithm: nothing to point out
    ax = report.tracking_figures(result)["tracking_errors.png"].axes[0]
    assert not any("global search" in label for label in legend_labels(ax))


def test_plot_tracking_refuses_a_result_whose_arrays_disagree(tmp_path: Path) -> None:
    result = fake_result(m=10)
    result.errors = result.errors[:4]
    with pytest.raises(InputError, match="errors 4") as err:
        report.plot_tracking(result, tmp_path)
    assert err.value.name == "result"
    result = fake_result(m=10)
    result.joint_names = JOINTS[:3]
    with pytest.raises(InputError, match="joint names"):
        report.plot_tracking(result, tmp_path)
    assert not any(tmp_path.iterdir())  # checked before anything was drawn or written


def test_a_long_run_draws_its_per_point_series_as_lines_and_a_short_one_as_dots() -> None:
    from tracking_support import hand_built

    from coopik.report.run_plots import MARKED_POINTS

    for points, marker in ((MARKED_POINTS, "."), (MARKED_POINTS + 1, "None")):
        errors = report.tracking_figures(hand_built(points))["tracking_errors.png"]
        lines = [line for ax in errors.axes for line in ax.get_lines() if len(line.get_xdata()) == points]
        assert lines and {line.get_marker() for line in lines} == {marker}, points


def test_study_path_and_joint_figures_show_no_offset_on_their_axes(youbot_pair, tmp_path: Path, unwritten) -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    still = {p: fake_result(m=20, seed=i) for i, p in enumerate(PATHS)}
    for r in still.values():
        r.x[:, :] = 0.25 + 1e-14 * np.arange(20)[:, None]  # every joint held still to 1e-13
        r.positions[:, :, 1] = 0.1 + 1e-13 * np.arange(20)[:, None]
    report.plot_joints(still, tmp_path / "joints.png", groups=joint_groups(youbot_pair))
    report.plot_runs_overlay({p: [r] for p, r in still.items()}, tmp_path / "overlay.png")
    report.plot_paths_xy(still, tmp_path / "xy.png")
    assert len(unwritten) == 3
    for fig, file in unwritten:
        FigureCanvasAgg(fig).draw()
        for ax in fig.axes:
            for axis in (ax.xaxis, ax.yaxis):
                assert axis.get_major_formatter().get_offset() == "", file.name


def test_a_legend_past_the_fixed_margins_widens_the_image_and_one_inside_leaves_it_as_laid_out(tmp_path: Path) -> None:
    from matplotlib.figure import Figure
    from PIL import Image

    from coopik.report.canvas import save_figure

    def saved(label: str) -> tuple[int, int]:
        fig = Figure(figsize=(4, 3))
        ax = fig.add_subplot()
        ax.plot([0, 1], label=label)
        ax.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0))  # right of the panel, as the joint legends
        fig.subplots_adjust(right=0.55)
        with Image.open(save_figure(fig, tmp_path / f"{len(label)}.png", 100)) as image:
            return image.size

    assert saved("q1") == (400, 300)  # fits in the margin: the figure's own size
    width, _ = saved("tg_arm_left_tool_link (a team's joint name)")
    assert width > 400  # would have been cut at the figure's edge
