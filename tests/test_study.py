"""Tests of coopik.study: a tiny study runs (on a one-worker LocalCluster), writes its files, and a
second call skips it all; a partial job is resumed to the numbers of an uninterrupted run; study
files (YAML grids) are validated with file, line and field, and run to results.csv and summary.md.
A study on a real multi-process Dask cluster with a killed worker is in test_study_dask.py."""

from __future__ import annotations

import csv
import dataclasses
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

import coopik
from coopik import paper, study
from coopik.cli import main
from coopik.exceptions import CoopikError, TaskError
from coopik.task import load_task

ROOT = Path(__file__).resolve().parents[1]

PATHS = ["sinusoidal", "rose"]
BASELINE = "cfpso" if "cfpso" in coopik.optimizers.names() else "de"
ALGORITHMS = ["sde", BASELINE]
M, RUNS = 5, 2


def summaries(out: Path) -> dict[Path, int]:
    return {p: p.stat().st_mtime_ns for p in sorted(out.rglob("summary.json"))}


@pytest.fixture(scope="module")
def tiny(tmp_path_factory) -> tuple[Path, int]:
    out = tmp_path_factory.mktemp("study")
    status = study.run_study(
        paths=PATHS, algorithms=ALGORITHMS, runs=RUNS, points=M, seed=3, workers=1, out=out, progress=False
    )
    return out, status


def test_constants() -> None:
    assert study.STUDY_PATHS == ("sinusoidal", "circular", "trapezoidal", "rose")
    assert study.PART1_ALGORITHMS == ("sde", "cfpso", "fpa", "kabc", "hybrid")
    h, q = np.pi / 2, np.pi / 4
    assert np.allclose(paper.PART1_X0, [0, 0, 0, 0, h, -h, h, 0, 0, -0.5, 0, 0, h, -h, h, 0])
    assert np.allclose(paper.PART2_X0, [0, 0, 0, 0, q, q, q, 0, 0, -0.5, 0, 0, q, q, q, 0])


def test_tiny_study_writes_every_job_and_the_report(tiny) -> None:
    out, status = tiny
    assert status in (0, 1)
    for a in ALGORITHMS:
        for p in PATHS:
            result = coopik.TrackingResult.load(out / "part1" / a / p)
            assert result.completed == M and result.algorithm == a
            assert np.allclose(result.x0, paper.PART1_X0)
    for p in PATHS:
        seeds = [coopik.TrackingResult.load(out / "part2" / p / f"run_{i:02d}").seed for i in (1, 2)]
        assert seeds == [3, 4]  # seed + i - 1
        assert np.allclose(coopik.TrackingResult.load(out / "part2" / p / "run_01").x0, paper.PART2_X0)
    report = {p.name for p in out.iterdir() if p.is_file()}
    assert report == {
        "study.json",
        "results.csv",
        "table2.md",
        "part2_runs.md",
        "fig06_position_error.png",
        "fig07_motion_error.png",
        "fig08_time_per_point.png",
        "fig09_paths_xy_sde.png",
        "fig10_paths_3d_sde.png",
        "fig11_joints_mm1_sde.png",
        "fig12_joints_mm2_sde.png",
        "fig13_runs_overlay_sde.png",
    } | ({"fig11_joints_mm1_cfpso.png", "fig12_joints_mm2_cfpso.png"} if BASELINE == "cfpso" else set())
    for name in report:
        assert (out / name).stat().st_size > 0, name
    table = (out / "table2.md").read_text()
    assert "6.8059e-05" in table and "SDE ours" in table
    record = json.loads((out / "study.json").read_text())
    assert sorted(o["status"] for o in record["outcomes"]) == ["ran"] * 8
    sde = [coopik.TrackingResult.load(out / "part1" / "sde" / p) for p in PATHS]
    assert status == (0 if all(r.found.all() for r in sde) and _part2_found(out) else 1)


def _part2_found(out: Path) -> bool:
    return all(coopik.TrackingResult.load(f.parent).found.all() for f in (out / "part2").rglob("summary.json"))


def test_second_call_skips_finished_jobs(tiny, monkeypatch, capsys) -> None:
    out, status = tiny
    before = summaries(out)
    assert len(before) == 8
    monkeypatch.setattr("coopik.report.write_report", lambda *a, **k: [])  # the report was tested above
    again = study.run_study(
        paths=PATHS, algorithms=ALGORITHMS, runs=RUNS, points=M, seed=3, workers=1, out=out, progress=False
    )
    assert again == status
    assert summaries(out) == before  # no job folder was written again
    record = json.loads((out / "study.json").read_text())
    assert [o["status"] for o in record["outcomes"]] == ["skipped"] * 8
    assert "8 already complete" in capsys.readouterr().out


def test_job_status_tells_complete_partial_and_foreign(tiny, tmp_path: Path) -> None:
    out, _ = tiny
    job = study.study_jobs(["rose"], ["sde"], 0, M, 3, out)[0]
    assert study.job_status(job) == "complete"
    other_m = study.StudyJob(1, "sde", "rose", 0, 3, M + 1, job.folder)
    assert study.job_status(other_m) == "missing"  # written by another M: run it again
    other_seed = study.StudyJob(1, "sde", "rose", 0, 4, M, job.folder)
    assert study.job_status(other_seed) == "missing"
    partial = tmp_path / "partial"
    result = coopik.TrackingResult.load(job.folder)
    summary = json.loads((Path(job.folder) / "summary.json").read_text())
    summary.update(status="partial", completed=2)
    partial.mkdir()
    (partial / "summary.json").write_text(json.dumps(summary))
    assert study.job_status(study.StudyJob(1, "sde", "rose", 0, 3, M, str(partial))) == "partial"
    assert result.completed == M


def test_jobs_order_and_folders(tmp_path: Path) -> None:
    jobs = study.study_jobs(["circular"], ["sde", "fpa"], 3, 10, 7, tmp_path)
    assert [j.name for j in jobs] == [
        "part1 fpa/circular",
        "part1 sde/circular",
        "part2 sde/circular/run_01",
        "part2 sde/circular/run_02",
        "part2 sde/circular/run_03",
    ]
    assert jobs[0].folder == str(tmp_path / "part1" / "fpa" / "circular")
    assert jobs[-1].folder == str(tmp_path / "part2" / "circular" / "run_03") and jobs[-1].seed == 9


@pytest.mark.parametrize(
    "kwargs",
    [
        {"paths": ["spiral"]},
        {"algorithms": ["nope"]},
        {"runs": -1},
        {"points": 1},
        {"workers": 0},
        {"workers": None, "scheduler": ""},
        {"workers": 2, "scheduler": "tcp://127.0.0.1:8786"},
    ],
)
def test_bad_input_is_refused_before_any_work(kwargs, tmp_path: Path) -> None:
    args = {
        "paths": ["rose"],
        "algorithms": ["sde"],
        "runs": 0,
        "points": 3,
        "workers": 1,
        "out": tmp_path / "s",
        "progress": False,
    } | kwargs
    with pytest.raises(CoopikError):
        study.run_study(**args)
    assert not (tmp_path / "s").exists()


def _rows(file: Path, skip: tuple[str, ...] = ()) -> list[list[str]]:
    with open(file) as f:
        rows = list(csv.reader(f))
    keep = [i for i, h in enumerate(rows[0]) if h not in skip]
    return [[r[i] for i in keep] for r in rows]


def _same_run(a: Path, b: Path) -> None:
    """Equal numbers: trajectory.csv whole, metrics.csv but the solve time (and the row checksum covering it)."""
    assert _rows(a / "trajectory.csv") == _rows(b / "trajectory.csv")
    assert _rows(a / "metrics.csv", ("time", "crc32")) == _rows(b / "metrics.csv", ("time", "crc32"))


def test_results_csv_has_one_row_per_job(tiny) -> None:
    out, _ = tiny
    with open(out / "results.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 8
    assert {
        "part",
        "task",
        "algorithm",
        "run",
        "seed",
        "points",
        "found",
        "rms_mm1_tool",
        "rms_mm2_tool",
        "max_error",
        "motion_mean",
        "time_mean",
        "folder",
    } <= set(rows[0])
    for row in rows:
        result = coopik.TrackingResult.load(row["folder"])
        assert float(row["rms_mm2_tool"]) == result.rms[1] and int(row["found"]) == result.found.sum()
        assert float(row["max_error"]) == result.errors.max() and int(row["points"]) == M


def test_a_partial_job_is_resumed_to_the_uninterrupted_numbers(tiny, tmp_path: Path) -> None:
    out, _ = tiny
    copy = tmp_path / "study"
    shutil.copytree(out, copy)
    folder = copy / "part2" / "rose" / "run_02"
    full = coopik.TrackingResult.load(folder)
    keep = 2
    cut = {
        f: getattr(full, f)[:keep]
        for f in (
            "x",
            "errors",
            "positions",
            "motion",
            "max_step",
            "time",
            "generations",
            "evaluations",
            "found",
            "in_bounds",
            "phase",
        )
    }
    shutil.rmtree(folder)
    dataclasses.replace(full, **cut).save(folder)
    job = next(j for j in study.study_jobs(PATHS, ALGORITHMS, RUNS, M, 3, copy) if j.folder == str(folder))
    assert study.job_status(job) == "partial"
    study.run_study(
        paths=PATHS, algorithms=ALGORITHMS, runs=RUNS, points=M, seed=3, workers=1, out=copy, progress=False
    )
    record = json.loads((copy / "study.json").read_text())
    assert sorted(o["status"] for o in record["outcomes"]) == ["resumed"] + ["skipped"] * 7
    assert study.job_status(job) == "complete"
    _same_run(folder, out / "part2" / "rose" / "run_02")
    assert np.array_equal(coopik.TrackingResult.load(folder).time[:keep], full.time[:keep])  # the saved points kept


# ---- study files -----------------------------------------------------------------------------


def _study_file(folder: Path, text: str) -> Path:
    tasks = folder / "tasks"
    tasks.mkdir(exist_ok=True)
    shutil.copy(ROOT / "examples" / "tasks" / "circular.yaml", tasks / "circular.yaml")
    file = folder / "grid.yaml"
    file.write_text(text)
    return file


GRID = """\
tasks: [tasks/circular.yaml]
algorithms: [sde]
seeds: [5]
settings:
  F: [0.4, 0.6]
  population: 20
points: 5
output: {dir: out}
"""


def test_a_study_file_runs_its_grid(tmp_path: Path, capsys) -> None:
    file = _study_file(tmp_path, GRID)
    assert main(["study", str(file), "--no-progress", "--workers", "1"]) in (0, 1)
    out = tmp_path / "out"
    with open(out / "results.csv") as f:
        rows = list(csv.DictReader(f))
    assert [(r["task"], r["algorithm"], r["seed"], r["F"], r["population"], r["points"]) for r in rows] == [
        ("circular", "sde", "5", "0.4", "20", "5"),
        ("circular", "sde", "5", "0.6", "20", "5"),
    ]
    assert {"found", "rms_mm1_tool", "rms_mm2_tool", "max_error", "motion_mean", "time_mean"} <= set(rows[0])
    summary = (out / "summary.md").read_text()
    assert "| circular | sde | 0.4 | 20 | 1/1 |" in summary and "| circular | sde | 0.6 | 20 | 1/1 |" in summary
    assert {p.name for p in out.iterdir() if p.is_file()} == {"results.csv", "summary.md", "study.json"}

    # each job equals the same run tracked directly: the task's solver, objective and x0, the swept F
    folder = out / "circular" / "sde" / "F=0.6,population=20" / "seed_5"
    assert rows[1]["folder"] == str(folder)
    task = load_task(file.parent / "tasks" / "circular.yaml").with_overrides(points=5)
    robot = task.build_robot()
    settings = coopik.make_settings("sde", **(dict(task.solver.settings) | {"F": 0.6, "population": 20}))
    coopik.track_path(
        robot,
        task.path_points(),
        task.relative_array(robot),
        task.initial_x(robot),
        "sde",
        settings,
        5,
        progress=False,
        objective=coopik.ProblemSettings.from_dict(task.solver.objective),
        out=tmp_path / "direct",
    )
    _same_run(folder, tmp_path / "direct")
    assert coopik.TrackingResult.load(folder).settings["F"] == 0.6

    capsys.readouterr()
    assert main(["study", str(file), "--no-progress"]) in (0, 1)  # everything complete: nothing runs
    assert "2 already complete" in capsys.readouterr().out


def test_the_shipped_sweep_is_a_valid_grid(tmp_path: Path) -> None:
    grid = study.load_study_file(ROOT / "examples" / "studies" / "sde_F_CR_sweep.yaml")
    assert grid.settings == {"F": [0.4, 0.5, 0.6], "CR": [0.7, 0.9]} and grid.seeds == [1, 2] and grid.points == 20
    assert grid.output_dir.resolve() == (ROOT / "results" / "sde_F_CR_sweep").resolve()
    jobs = study.study_file_jobs(grid, tmp_path)
    assert len(jobs) == 12 and {j.points for j in jobs} == {20}
    assert jobs[0].folder == str(tmp_path / "circular" / "sde" / "F=0.4,CR=0.7" / "seed_1")
    assert {(j.settings.F, j.settings.CR, j.seed) for j in jobs} == {
        (f, c, s) for f in (0.4, 0.5, 0.6) for c in (0.7, 0.9) for s in (1, 2)
    }
    assert all(study.job_status(j) == "missing" for j in jobs)


@pytest.mark.parametrize(
    "text, where, words",
    [
        ("tasks: [tasks/circular.yaml]\nseed: [1]\n", "line 2: seed", "unknown key 'seed'; allowed keys here: tasks"),
        ("tasks: [tasks/circular.yaml]\noutput: {folder: x}\n", "line 2: output.folder", "allowed keys here: dir"),
        ("algorithms: [sde]\n", "tasks", "required key 'tasks' is missing"),
        ("tasks: [tasks/none.yaml]\n", "line 1: tasks[0]", "task file not found"),
        (
            "tasks:\n  - tasks/circular.yaml\nalgorithms: [sde, nope]\n",
            "line 3: algorithms[1]",
            "unknown algorithm 'nope'",
        ),
        ("tasks: [tasks/circular.yaml]\nsettings:\n  G: [1, 2]\n", "line 3: settings.G", "'sde' has no setting 'G'"),
        ("tasks: [tasks/circular.yaml]\nsettings:\n  F: [0.5, 5.0]\n", "line 3: settings.F[1]", "F"),
        ("tasks: [tasks/circular.yaml]\nsettings:\n  F: [0.5, 0.5]\n", "line 3: settings.F[1]", "listed twice"),
        ("tasks: [tasks/circular.yaml]\nseeds: [1, 1]\n", "line 2: seeds[1]", "seed 1 is listed twice"),
        ("tasks: [tasks/circular.yaml]\nseeds: {first: 1}\n", "line 2: seeds", "'count' is missing"),
        ("tasks: [tasks/circular.yaml]\npoints: 1\n", "line 2: points", "greater than or equal to 2"),
    ],
)
def test_a_bad_study_file_names_its_line_and_field(text: str, where: str, words: str, tmp_path: Path) -> None:
    file = _study_file(tmp_path, text)
    with pytest.raises(TaskError) as caught:
        study.load_study_file(file)
    message = str(caught.value)
    assert message.startswith(str(file)) and where in message and words in message, message


def test_study_file_refuses_the_paper_study_options(tmp_path: Path, capsys) -> None:
    file = _study_file(tmp_path, GRID)
    assert main(["study", str(file), "--runs", "3"]) == 2
    assert "--runs: not with a study file" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()
