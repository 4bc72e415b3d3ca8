"""Tests of coopik.study.study_file: study files (YAML grids of tasks x algorithms x seeds x settings)
are validated with file, line and field, and run to results.csv and summary.md, each job equal to the
same run tracked directly."""

from __future__ import annotations

import csv
import shutil
from pathlib import Path

import pytest
from study_support import same_run, scheduler_here

import coopik
from coopik import study
from coopik.cli.commands import main
from coopik.exceptions import TaskError
from coopik.task import load_task

ROOT = Path(__file__).resolve().parents[2]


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


@pytest.fixture(scope="module")
def scheduler():
    """A Dask scheduler in this process for the studies run here: a study's own LocalCluster (test_study.py)
    would start a worker process, importing coopik and loading its kernels again, for each."""
    pytest.importorskip("distributed")
    with scheduler_here() as address:
        yield address


def test_a_study_file_runs_its_grid(tmp_path: Path, capsys, scheduler) -> None:
    file = _study_file(tmp_path, GRID)
    assert main(["study", str(file), "--no-progress", "--scheduler", scheduler]) in (0, 1)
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
    same_run(folder, tmp_path / "direct")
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
        (
            "tasks: [tasks/circular.yaml]\npoints: 1000000000000\n",
            "line 2: points",
            "must be at most 1000000 points (coopik.paths.MAX_POINTS), got 1000000000000",
        ),
        # absurd grids: refused at their longest axis, naming the cap, before any list of jobs is made
        (
            "tasks: [tasks/circular.yaml]\nseeds: {count: 100000000}\n",
            "line 2: seeds.count",
            "100000000 seeds = 100000000 jobs, more than the 10000 a study may have (coopik.study.jobs.MAX_JOBS)",
        ),
        (
            "tasks: [tasks/circular.yaml]\nseeds: {count: 200}\nsettings:\n  F: [0.1, 0.2, 0.3, 0.4, 0.5, 0.6]\n"
            "  CR: [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9]\n",
            "line 2: seeds",
            "1 tasks x 1 algorithms x 6 settings.F x 9 settings.CR x 200 seeds = 10800 jobs",
        ),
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


def test_the_job_cap_is_read_when_a_study_file_is_loaded(tmp_path: Path, monkeypatch) -> None:
    file = _study_file(tmp_path, "tasks: [tasks/circular.yaml]\nseeds: {count: 3}\n")
    assert len(study.load_study_file(file).seeds) == 3
    monkeypatch.setattr(study.jobs, "MAX_JOBS", 2)
    with pytest.raises(TaskError, match=r"seeds.count: 3 seeds = 3 jobs, more than the 2"):
        study.load_study_file(file)


@pytest.mark.slow
def test_coopik_study_exits_1_listing_the_jobs_whose_points_missed_the_tolerance(
    tmp_path: Path, capsys, scheduler
) -> None:
    # one generation of a population of 5: sde cannot reach 1e-4 m on the circle's first points
    file = _study_file(
        tmp_path,
        "tasks: [tasks/circular.yaml]\nalgorithms: [sde]\nseeds: [1]\n"
        "settings: {population: 5, max_generations: 1}\npoints: 3\noutput: {dir: out}\n",
    )
    code = main(["study", str(file), "--no-progress", "--scheduler", scheduler])
    err = capsys.readouterr().err
    assert code == 1, err
    assert "that missed the tolerance: " in err and "circular" in err, err
    assert "Traceback" not in err
    with open(tmp_path / "out" / "results.csv") as f:
        (row,) = list(csv.DictReader(f))
    assert int(row["found"]) < 3  # the exit status says what the saved results say
