"""Glue tests: behaviours that cross modules and that a mutation run showed nothing else checks.

- warm start: ``solve_ik`` / ``track_path`` with ``warm_start=True`` put x_prev into the
  initial population (coopik.solvers.population -> coopik.optimizers.base);
- result flags: ``found``, ``in_bounds`` and ``rms`` of a run that is NOT fully found and
  leaves the bounds, in memory, in ``metrics.csv``/``summary.json`` and loaded back, all
  against an independent recomputation from x and the targets;
- task settings through ``coopik track``: ``solver.objective`` and ``solver.settings``
  reach the solver and are recorded;
- the overwrite guard: a second run into a folder that holds a run is refused and the
  folder is left byte-identical;
- ``coopik.report.plot_tracking`` plots the result's own data (checked on the Figure
  objects, not on PNG bytes).
"""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

import coopik
import coopik.report as report
from coopik import paper
from coopik.cli import commands as cli
from coopik.exceptions import ResultsError
from coopik.optimizers import SDESettings
from coopik.run.result_files import METRICS, SUMMARY, TRAJECTORY

ARM2_MM1 = 4  # mm1_arm_joint_2, bounds [0, 2.70526] rad


# ---- helpers ---------------------------------------------------------------------------------


def recomputed_errors(robot, x, targets):
    """(K, n_ee) ||p_k* - p_k(x)||, from the robot's FK (independent of the solver's own numbers)."""
    return np.linalg.norm(robot.positions(np.atleast_2d(x)) - targets, axis=2)


def recomputed_in_bounds(robot, x):
    lower, upper = robot.bounds
    x = np.atleast_2d(x)
    return np.all((x >= lower) & (x <= upper), axis=1)


def metrics_column(folder, name):
    with open(folder / METRICS, newline="") as f:
        rows = list(csv.DictReader(f))
    return [row[name] for row in rows]


def snapshot(folder):
    return {p.relative_to(folder): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


# ---- 1. warm start ---------------------------------------------------------------------------


def test_warm_start_puts_x_prev_into_the_population_so_a_target_at_x_prev_is_found_at_generation_0(youbot_pair):
    robot, x_prev = youbot_pair, paper.x0(1)
    p = robot.positions(x_prev)[0]
    kwargs = dict(algorithm="sde", settings=SDESettings(max_generations=1))
    warm = coopik.solve_ik(robot, p[0], [p[1] - p[0]], x_prev, warm_start=True, rng=3, **kwargs)
    assert warm.found and warm.generations == 0
    np.testing.assert_array_equal(warm.x, x_prev)
    np.testing.assert_array_equal(warm.errors, 0.0)
    # without it, a uniform population of 30 in a 16-D box does not hold x_prev
    cold = coopik.solve_ik(robot, p[0], [p[1] - p[0]], x_prev, warm_start=False, rng=3, **kwargs)
    assert not cold.found and cold.generations == 1
    assert np.abs(cold.x - x_prev).max() > 0.1


def test_track_path_with_warm_start_stays_at_x0_on_a_path_that_holds_still(youbot_pair):
    robot = youbot_pair
    p = robot.positions(paper.PART1_X0)[0]
    path = np.repeat(p[:1], 3, axis=0)
    result = coopik.track_path(
        robot,
        path,
        [p[1] - p[0]],
        paper.PART1_X0,
        algorithm="sde",
        rng=0,
        progress=False,
        settings=SDESettings(max_generations=1),
        warm_start=True,
    )
    assert result.warm_start
    assert result.found.all()
    np.testing.assert_array_equal(result.generations, 0)
    np.testing.assert_array_equal(result.x, np.repeat(paper.PART1_X0[None], 3, axis=0))
    np.testing.assert_array_equal(result.motion, 0.0)


# ---- 2. result flags: a run that misses and leaves the bounds ---------------------------------


def _at_bound_setup(robot):
    """x0 with MM1's arm joint 2 on its lower bound (0), and a master target that needs it at -0.03.

    The paper's penalty tolerates a small violation: the minimiser of f' puts the joint about
    1.8e-4 rad below its bound and stops about 5 mm short (a miss outside the bounds), while
    MM2 (away from its bounds) reaches its target: the two errors differ.
    """
    x0 = paper.x0(1)
    x0[ARM2_MM1] = 0.0
    beyond = x0.copy()
    beyond[ARM2_MM1] = -0.03
    p0, p1 = robot.positions(x0)[0], robot.positions(beyond)[0]
    relative = [p0[1] - p0[0]]
    return x0, relative, p0[0], p1[0]


@pytest.fixture(scope="module")
def mixed_run(youbot_pair, tmp_path_factory):
    """A saved sde run (warm start, strict_bounds off) with a found point at x0, a missed point
    outside the bounds, and a point back at the start."""
    robot = youbot_pair
    x0, relative, start, beyond = _at_bound_setup(robot)
    path = np.array([start, beyond, start])
    out = tmp_path_factory.mktemp("mixed")
    result = coopik.track_path(
        robot,
        path,
        relative,
        x0,
        algorithm="sde",
        rng=2,
        progress=False,
        warm_start=True,
        objective=coopik.ProblemSettings(strict_bounds=False),
        out=out,
    )
    return result, out


def test_mixed_run_is_really_mixed(mixed_run, youbot_pair):
    """The premise of the tests below: found and missed points, in and out of the bounds, unequal errors."""
    result, _ = mixed_run
    errors = recomputed_errors(youbot_pair, result.x, result.targets)
    inside = recomputed_in_bounds(youbot_pair, result.x)
    assert errors[0].max() < 1e-12 and errors[1, 0] > 1e-3  # found at x0, then ~5 mm short
    assert inside[0] and not inside[1]
    assert abs(errors[1, 0] - errors[1, 1]) > 1e-3  # MM1 misses, MM2 reaches


def test_found_and_in_bounds_match_a_recomputation_from_x_and_the_targets(mixed_run, youbot_pair):
    result, _ = mixed_run
    errors = recomputed_errors(youbot_pair, result.x, result.targets)
    np.testing.assert_allclose(result.errors, errors, rtol=0, atol=1e-12)
    # strict_bounds off (the paper's rule): found = every error below the tolerance, bounds aside
    np.testing.assert_array_equal(result.found, errors.max(axis=1) < result.tolerance)
    np.testing.assert_array_equal(result.in_bounds, recomputed_in_bounds(youbot_pair, result.x))
    np.testing.assert_array_equal(result.failed, np.flatnonzero(errors.max(axis=1) >= result.tolerance))


def test_solve_ik_reports_an_answer_outside_the_bounds_as_out_of_bounds_and_not_found(youbot_pair):
    robot = youbot_pair
    x0, relative, _, beyond = _at_bound_setup(robot)
    for strict in (False, True):
        sol = coopik.solve_ik(
            robot, beyond, relative, x0, algorithm="sde", rng=0, objective=coopik.ProblemSettings(strict_bounds=strict)
        )
        inside = bool(recomputed_in_bounds(robot, sol.x)[0])
        errors = recomputed_errors(robot, sol.x, np.vstack([beyond, beyond + relative[0]])[None])[0]
        assert sol.in_bounds == inside, f"strict_bounds={strict}"
        assert sol.found == bool(errors.max() < 1e-4 and (inside or not strict)), f"strict_bounds={strict}"
        if not strict:
            assert not inside  # the penalty lets the joint slip below its bound


def test_rms_is_the_root_mean_square_of_the_errors_not_their_mean(mixed_run):
    result, _ = mixed_run
    expected = np.sqrt(np.mean(result.errors**2, axis=0))
    assert np.abs(expected - result.errors.mean(axis=0)).max() > 1e-4  # unequal errors: rms != mean
    np.testing.assert_allclose(result.rms, expected, rtol=1e-12, atol=0)
    by_hand = [math.sqrt(sum(e * e for e in result.errors[:, j]) / result.completed) for j in range(2)]
    np.testing.assert_allclose(result.rms, by_hand, rtol=1e-12)


def test_saved_metrics_and_summary_record_the_recomputed_flags_and_rms(mixed_run, youbot_pair):
    result, out = mixed_run
    errors = recomputed_errors(youbot_pair, result.x, result.targets)
    found = errors.max(axis=1) < result.tolerance
    inside = recomputed_in_bounds(youbot_pair, result.x)
    assert metrics_column(out, "found") == [str(int(v)) for v in found]
    assert metrics_column(out, "in_bounds") == [str(int(v)) for v in inside]
    summary = json.loads((out / SUMMARY).read_text())
    assert summary["points_below_tolerance"] == int(found.sum())
    assert summary["points_missing_tolerance"] == np.flatnonzero(~found).tolist()
    assert summary["points_outside_bounds"] == np.flatnonzero(~inside).tolist()
    rms = np.sqrt(np.mean(errors**2, axis=0))
    np.testing.assert_allclose([summary["rms_error"][e] for e in result.end_effectors], rms, rtol=1e-9)


def test_loaded_result_has_the_recomputed_flags_and_rms(mixed_run, youbot_pair):
    result, out = mixed_run
    loaded = coopik.TrackingResult.load(out)
    errors = recomputed_errors(youbot_pair, loaded.x, loaded.targets)
    np.testing.assert_array_equal(loaded.found, errors.max(axis=1) < loaded.tolerance)
    np.testing.assert_array_equal(loaded.in_bounds, recomputed_in_bounds(youbot_pair, loaded.x))
    np.testing.assert_allclose(loaded.rms, np.sqrt(np.mean(errors**2, axis=0)), rtol=1e-9)
    np.testing.assert_array_equal(loaded.found, result.found)
    np.testing.assert_array_equal(loaded.in_bounds, result.in_bounds)


def test_hand_built_result_round_trips_found_and_in_bounds_through_the_files(mixed_run, tmp_path):
    """Every combination of the two flags, written and read back (the writer's columns)."""
    result, _ = mixed_run
    built = coopik.TrackingResult.load(_copy_of(result, tmp_path / "src"))
    k = built.completed
    built.found = np.array([True, False, False])[:k]
    built.in_bounds = np.array([False, True, False])[:k]
    built.save(tmp_path / "dst")
    again = coopik.TrackingResult.load(tmp_path / "dst")
    np.testing.assert_array_equal(again.found, built.found)
    np.testing.assert_array_equal(again.in_bounds, built.in_bounds)
    assert metrics_column(tmp_path / "dst", "found") == ["1", "0", "0"][:k]
    assert metrics_column(tmp_path / "dst", "in_bounds") == ["0", "1", "0"][:k]


def _copy_of(result, folder):
    result.save(folder)
    return folder


# ---- 3. task settings through the CLI --------------------------------------------------------


TASK = """\
robot: {{model: youbots, end_effectors: [mm1_tool, mm2_tool]}}
task:
  relative: [[0.0, -0.5, 0.0]]
  initial: {x0}
  path: {{type: waypoints, waypoints: {waypoints}}}
solver:
  algorithm: sde
  seed: 4
  settings: {{max_generations: 3}}
  objective: {{tolerance: 0.05}}
output: {{dir: {out}}}
"""


# MM1's gripper at x0 is at (0.5517, 0, 0.4009); the path moves 2 cm a point along x from there.
# With --warm-start, x_prev (x0) is in every population: points within 5 cm of it are found at
# generation 0 (2 and 4 cm short, errors far above the paper's 1e-4 m), the rest miss in 3 generations.
WAYPOINTS = [[0.5517 + 0.02 * k, 0.0, 0.4009] for k in range(6)]


@pytest.fixture(scope="module")
def cli_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("cli")
    task = folder / "task.yaml"
    out = folder / "results"
    task.write_text(TASK.format(x0=json.dumps(paper.PART1_X0.tolist()), waypoints=json.dumps(WAYPOINTS), out=out))
    code = cli.main(["track", str(task), "--warm-start", "--no-html", "--no-plots", "--no-progress"])
    return task, out, code


def test_cli_track_records_the_task_objective_and_settings(cli_run):
    task, out, code = cli_run
    summary = json.loads((out / SUMMARY).read_text())
    assert summary["algorithm"] == "sde"
    assert summary["seed"] == 4
    assert summary["warm_start"] is True
    assert summary["objective"]["tolerance"] == 0.05
    assert summary["tolerance"] == 0.05
    assert summary["settings"]["max_generations"] == 3
    # everything else at its default
    defaults = coopik.ProblemSettings().to_dict()
    assert {k: v for k, v in summary["objective"].items() if k != "tolerance"} == {
        k: v for k, v in defaults.items() if k != "tolerance"
    }
    assert {k: v for k, v in summary["settings"].items() if k != "max_generations"} == {
        k: v for k, v in SDESettings().to_dict().items() if k != "max_generations"
    }


def test_cli_track_solves_with_the_task_objective_and_settings(cli_run, youbot_pair):
    task, out, code = cli_run
    result = coopik.TrackingResult.load(out)
    assert result.completed == 6
    assert result.tolerance == 0.05
    assert (result.generations <= 3).all()
    errors = recomputed_errors(youbot_pair, result.x, result.targets)
    found = (errors.max(axis=1) < 0.05) & recomputed_in_bounds(youbot_pair, result.x)
    np.testing.assert_array_equal(result.found, found)
    # the 5 cm tolerance is what made points 1 and 2 count as found: with the paper's 1e-4 m they would not
    np.testing.assert_array_equal(found, [True, True, True, False, False, False])
    np.testing.assert_allclose(errors.max(axis=1)[:3], [0.0, 0.02, 0.04], atol=1e-9)
    # a point that met 5 cm stopped there, before the generation budget; the others used all 3
    np.testing.assert_array_equal(result.generations[found], 0)
    np.testing.assert_array_equal(result.generations[~found], 3)
    assert code == (0 if found.all() else 1)


# ---- 4. data safety: the overwrite guard -----------------------------------------------------


def test_a_second_run_into_a_folder_holding_a_run_raises_and_leaves_it_byte_identical(mixed_run, youbot_pair):
    result, out = mixed_run
    before = snapshot(out)
    assert {p.name for p in before} >= {TRAJECTORY, METRICS, SUMMARY}
    other = coopik.paths.circular(200)[:2]
    with pytest.raises(ResultsError, match="holds a saved run"):
        coopik.track_path(
            youbot_pair,
            other,
            paper.RELATIVE,
            paper.PART1_X0,
            algorithm="sde",
            rng=9,
            progress=False,
            settings=SDESettings(max_generations=2),
            out=out,
        )
    assert snapshot(out) == before


def test_cli_second_track_into_the_same_folder_exits_2_and_leaves_it_byte_identical(cli_run, capsys):
    task, out, _ = cli_run
    before = snapshot(out)
    code = cli.main(["track", str(task), "--no-html", "--no-plots", "--no-progress", "--seed", "11"])
    assert code == 2
    assert "--overwrite" in capsys.readouterr().err
    assert snapshot(out) == before


# ---- 5. plots: what is drawn, not PNG bytes --------------------------------------------------


@pytest.fixture
def drawn(monkeypatch):
    """The Figures run_plots.save_figure is given, in order (they are still written)."""
    figures = []
    save = report.run_plots.save_figure

    def record(fig, file, dpi):
        figures.append((fig, file))
        return save(fig, file, dpi)

    monkeypatch.setattr(report.run_plots, "save_figure", record)
    return figures


def _lines(ax):
    return [
        (line.get_label(), np.asarray(line.get_xdata(), float), np.asarray(line.get_ydata(), float), line.get_color())
        for line in ax.get_lines()
    ]


def _by_label(ax, label):
    found = [(x, y) for lab, x, y, _ in _lines(ax) if lab == label]
    assert len(found) == 1, f"expected one line labelled {label!r}, got {[line[0] for line in _lines(ax)]}"
    return found[0]


def _assert_has_line(ax, x, y, what):
    for _, lx, ly, _ in _lines(ax):
        if lx.shape == np.shape(x) and ly.shape == np.shape(y) and np.allclose(lx, x) and np.allclose(ly, y):
            return
    raise AssertionError(f"no line of {what}")


@pytest.mark.parametrize("partial", [False, True])
def test_plot_tracking_draws_the_results_errors_motion_time_positions_targets_and_joints(
    mixed_run, tmp_path, drawn, partial
):
    result, _ = mixed_run
    if partial:  # a partial run: K < M points solved, the desired path drawn whole
        result = coopik.TrackingResult.load(_copy_of(result, tmp_path / "run"))
        result.keep_first(2)
    written = report.plot_tracking(result, tmp_path / "plots")
    assert [p.name for p in written] == ["tracking_paths.png", "tracking_errors.png", "tracking_joints.png"]
    assert all(p.is_file() for p in written)
    (paths_fig, _), (errors_fig, _), (joints_fig, _) = drawn
    K, targets, obtained = result.completed, result.targets, result.positions
    k = np.arange(K)  # points counted from 0, as in the CSV files

    # paths: desired (the whole path of every end-effector) and obtained, x-y and z vs k
    ax_xy, ax_z = paths_fig.axes[:2]
    for e, name in enumerate(result.end_effectors):
        x, y = _by_label(ax_xy, f"{name} obtained")
        np.testing.assert_allclose(x, obtained[:, e, 0])
        np.testing.assert_allclose(y, obtained[:, e, 1])
        _assert_has_line(ax_xy, targets[:, e, 0], targets[:, e, 1], f"the desired x-y path of {name}")
        _assert_has_line(ax_z, k, obtained[:, e, 2], f"the obtained height of {name}")
        _assert_has_line(ax_z, np.arange(result.n_points), targets[:, e, 2], f"the desired height of {name}")

    # errors per end-effector (each its own), the tolerance, the motion split by unit, time vs k
    ax_err, *ax_motion, ax_time = errors_fig.axes
    for e, name in enumerate(result.end_effectors):
        x, y = _by_label(ax_err, f"e{e} ({name})")
        np.testing.assert_allclose(x, k)
        np.testing.assert_allclose(y, np.maximum(result.errors[:, e], 1e-12))
    _, tol = _by_label(ax_err, "tolerance")
    np.testing.assert_allclose(tol, result.tolerance)
    assert [ax.get_ylabel() for ax in ax_motion] == ["step of the lengths [m]", "step of the angles [rad]"]
    parts = [next(y for _, x, y, _ in _lines(ax) if x.shape == k.shape) for ax in ax_motion]
    # the squares of the lengths' and the angles' steps add up to the step from the point before
    step = np.linalg.norm(np.diff(np.vstack([result.x0, result.x]), axis=0), axis=1)
    np.testing.assert_allclose(np.hypot(*parts), step, rtol=1e-9, atol=2e-12)
    _assert_has_line(ax_time, k, result.time * 1e3, "the solve time [ms]")

    # every joint vs k, each once
    drawn_joints = [y for ax in joints_fig.axes for _, x, y, _ in _lines(ax) if x.shape == k.shape]
    assert len(drawn_joints) == len(result.joint_names)
    for j, name in enumerate(result.joint_names):
        assert any(np.array_equal(y, result.x[:, j]) for y in drawn_joints), f"joint {name} not drawn"


def test_plot_tracking_error_lines_differ_per_end_effector(mixed_run, tmp_path, drawn):
    """The premise that makes the check above bite: the two error curves differ in this run."""
    result, _ = mixed_run
    report.plot_tracking(result, tmp_path)
    ax_err = drawn[1][0].axes[0]
    _, y1 = _by_label(ax_err, f"e0 ({result.end_effectors[0]})")
    _, y2 = _by_label(ax_err, f"e1 ({result.end_effectors[1]})")
    assert not np.allclose(y1, y2)
    # and the desired path moves, so a path frozen at its first point would show
    assert np.ptp(result.targets[:, 0, 0]) > 1e-3 or np.ptp(result.targets[:, 0, 2]) > 1e-3
