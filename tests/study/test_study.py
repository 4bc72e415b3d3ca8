"""Tests of coopik.study's paper study: the jobs (coopik.study.jobs), a tiny study run (on a one-worker
LocalCluster, coopik.study.run and .engine) that returns its result and writes its files
(coopik.study.results and .reports), a second call that skips it all, and a partial job resumed to the
numbers of an uninterrupted run. Study files (YAML grids) are in test_study_file.py; a study on a real
multi-process Dask cluster with a killed worker is in test_study_dask.py."""

from __future__ import annotations

import csv
import dataclasses
import json
import re
import shutil
import socket
import time
from pathlib import Path

import numpy as np
import pytest
from study_support import same_run, scheduler_here

import coopik
from coopik import paper, study
from coopik.cli.commands import main
from coopik.exceptions import CoopikError, InputError

PATHS = ["sinusoidal", "rose"]
BASELINE = "cfpso" if "cfpso" in coopik.optimizers.names() else "de"
ALGORITHMS = ["sde", BASELINE]
M, RUNS = 5, 2


def summaries(out: Path) -> dict[Path, int]:
    return {p: p.stat().st_mtime_ns for p in sorted(out.rglob("summary.json"))}


def exit_status(result: study.StudyResult) -> int:
    """What `coopik study` exits with for ``result`` (1: some SDE point missed the tolerance)."""
    return 1 if result.missed else 0


@pytest.fixture(scope="module")
def tiny(tmp_path_factory) -> tuple[Path, study.StudyResult]:
    out = tmp_path_factory.mktemp("study")
    result = study.run_study(
        paths=PATHS, algorithms=ALGORITHMS, runs=RUNS, points=M, seed=3, workers=1, out=out, progress=False
    )
    return out, result


def test_constants() -> None:
    assert study.STUDY_PATHS == ("sinusoidal", "circular", "trapezoidal", "rose")
    assert study.PART1_ALGORITHMS == ("sde", "cfpso", "fpa", "kabc", "hybrid")
    h, q = np.pi / 2, np.pi / 4
    assert np.allclose(paper.PART1_X0, [0, 0, 0, 0, h, -h, h, 0, 0, -0.5, 0, 0, h, -h, h, 0])
    assert np.allclose(paper.PART2_X0, [0, 0, 0, 0, q, q, q, 0, 0, -0.5, 0, 0, q, q, q, 0])


def test_tiny_study_writes_every_job_and_the_report(tiny) -> None:
    out, ran = tiny
    assert isinstance(ran, study.StudyResult) and ran.out == out
    assert (ran.jobs, ran.ran, ran.resumed, ran.skipped, ran.done) == (8, 8, 0, 0, 8)
    assert ran.failures == [] and len(ran.rows) == 8 and ran.wall_time > 0 and ran.workers == 1
    ran.raise_for_failures()  # none failed: nothing to raise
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
    assert ran.files[0] == out / "results.csv" and {p.name for p in ran.files} == report - {"study.json"}
    table = (out / "table2.md").read_text()
    assert "6.8059e-05" in table and "SDE ours" in table
    assert "SDE ours" in ran.table and "### Part 2: 2 SDE runs per path" in ran.table
    record = json.loads((out / "study.json").read_text())
    assert sorted(o["status"] for o in record["outcomes"]) == ["ran"] * 8
    sde = [coopik.TrackingResult.load(out / "part1" / "sde" / p) for p in PATHS]
    assert exit_status(ran) == (0 if all(r.found.all() for r in sde) and _part2_found(out) else 1)
    assert all(m.startswith(("part1 ", "part2 ")) and ": k = " in m for m in ran.missed)


def _part2_found(out: Path) -> bool:
    return all(coopik.TrackingResult.load(f.parent).found.all() for f in (out / "part2").rglob("summary.json"))


def test_second_call_skips_finished_jobs(tiny, monkeypatch, capsys) -> None:
    out, ran = tiny
    before = summaries(out)
    assert len(before) == 8
    monkeypatch.setattr("coopik.report.write_report", lambda *a, **k: [])  # the report was tested above
    capsys.readouterr()
    again = study.run_study(
        paths=PATHS, algorithms=ALGORITHMS, runs=RUNS, points=M, seed=3, workers=1, out=out, progress=False
    )
    assert capsys.readouterr().out == ""  # the library returns data; the command prints it
    assert (again.ran, again.resumed, again.skipped, again.workers) == (0, 0, 8, 0)
    assert again.missed == ran.missed and again.rows == ran.rows
    assert summaries(out) == before  # no job folder was written again
    record = json.loads((out / "study.json").read_text())
    assert [o["status"] for o in record["outcomes"]] == ["skipped"] * 8
    assert len(record["invocations"]) == 2 and record["invocations"][0]["ran"] == 8

    argv = ["study", "--paths", *PATHS, "--algorithms", *ALGORITHMS, "--runs", str(RUNS), "--points", str(M)]
    code = main(argv + ["--seed", "3", "--workers", "1", "--out", str(out), "--no-progress"])
    assert code == exit_status(ran)
    printed = capsys.readouterr()
    assert printed.out.startswith(f"coopik study: 8 jobs (0 to run) -> {out} on a LocalCluster of 1 worker")
    assert "M = 5, runs = 2, seed = 3" in printed.out and "SDE ours" in printed.out
    assert "jobs: 0 ran, 0 resumed, 8 already complete; wall time" in printed.out
    assert f"tables and figures in {out}: results.csv" in printed.out
    assert ("SDE points that missed the tolerance" in printed.err) == bool(ran.missed)
    assert summaries(out) == before


def test_a_plan_runs_nothing(tiny) -> None:
    out, _ = tiny
    before = summaries(out)
    record = (out / "study.json").read_text()
    plan = study.plan_study(paths=PATHS, algorithms=ALGORITHMS, runs=RUNS, points=M, seed=3, workers=4, out=out)
    assert [j.name for j in plan.jobs] == [j.name for j in study.study_jobs(PATHS, ALGORITHMS, RUNS, M, 3, out)]
    assert plan.todo == 0 and set(plan.status.values()) == {"complete"} and plan.workers == 1
    assert plan.config == {"paths": PATHS, "algorithms": ALGORITHMS, "runs": RUNS, "points": M, "seed": 3}
    assert summaries(out) == before and (out / "study.json").read_text() == record


def test_failed_jobs_are_data_and_raise_on_demand(tmp_path: Path) -> None:
    failed = study.StudyResult(
        tmp_path, 3, 2, 0, 0, [("part1 sde/rose", "ResultsError: no")], [], [], "", [], 1.0, 1, "LocalCluster"
    )
    with pytest.raises(CoopikError, match=r"1 of 3 study job\(s\) failed .*: part1 sde/rose: ResultsError: no"):
        failed.raise_for_failures()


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
        {"workers": -1},
        {"workers": True},
        {"workers": 1.7},
        {"workers": 2.0},
        {"workers": "2"},
        {"workers": None, "scheduler": ""},
        {"workers": 2, "scheduler": "tcp://127.0.0.1:8786"},
        {"workers": None, "scheduler": "foo:bar:baz"},
        {"workers": None, "scheduler": "http://127.0.0.1:8786"},
        {"workers": None, "scheduler": "tcp://127.0.0.1"},
        {"workers": None, "scheduler": "tcp://127.0.0.1:0"},
        {"workers": None, "scheduler": "tcp://:8786"},
        {"runs": 10**8},
        {"points": 10**12},
        {"points": 2.5},
    ],
    ids=lambda kwargs: ",".join(f"{k}={v!r}" for k, v in kwargs.items()),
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
    with pytest.raises(CoopikError):
        study.plan_study(**args)
    assert not (tmp_path / "s").exists()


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


def test_a_partial_job_is_resumed_to_the_uninterrupted_numbers(tiny, tmp_path: Path, monkeypatch) -> None:
    out, _ = tiny
    monkeypatch.setattr("coopik.report.write_report", lambda *a, **k: [])  # the report was tested above
    copy = tmp_path / "study"
    shutil.copytree(out, copy)
    folder = copy / "part2" / "rose" / "run_02"
    full = coopik.TrackingResult.load(folder)
    keep = 2
    shutil.rmtree(folder)
    partial = dataclasses.replace(full)  # a copy: `full` stays whole for the check below
    partial.keep_first(keep)
    partial.save(folder)
    job = next(j for j in study.study_jobs(PATHS, ALGORITHMS, RUNS, M, 3, copy) if j.folder == str(folder))
    assert study.job_status(job) == "partial"
    # on a scheduler in this process: a LocalCluster of the study's own (as `tiny`'s) would start a
    # worker process that imports coopik and loads its kernels again for this one job
    with scheduler_here() as address:
        resumed = study.run_study(
            paths=PATHS,
            algorithms=ALGORITHMS,
            runs=RUNS,
            points=M,
            seed=3,
            workers=None,
            scheduler=address,
            out=copy,
            progress=False,
        )
    assert (resumed.ran, resumed.resumed, resumed.skipped) == (0, 1, 7)
    record = json.loads((copy / "study.json").read_text())
    assert sorted(o["status"] for o in record["outcomes"]) == ["resumed"] + ["skipped"] * 7
    assert study.job_status(job) == "complete"
    same_run(folder, out / "part2" / "rose" / "run_02")
    assert np.array_equal(coopik.TrackingResult.load(folder).time[:keep], full.time[:keep])  # the saved points kept


@pytest.mark.parametrize(
    "address, words",
    [
        ("foo:bar:baz", "expected tcp://HOST:PORT"),
        (
            "http://127.0.0.1:8787",
            "unknown scheme 'http'; expected one of tcp, tls, ws, wss, ucx (an http:// address is a dashboard",
        ),
        ("tcp://127.0.0.1:99999", "with a port in 1..65535"),
    ],
)
def test_a_malformed_scheduler_address_is_an_input_error_saying_what_is_expected(address, words) -> None:
    with pytest.raises(InputError, match=re.escape(words)) as caught:
        study.engine.check_engine(None, address)
    assert caught.value.name == "scheduler"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.parametrize("scheme", ["tcp", "ws"])
def test_an_unreachable_scheduler_is_refused_within_the_connect_timeout_saying_so(tmp_path: Path, scheme) -> None:
    address = f"{scheme}://127.0.0.1:{_free_port()}"  # loopback, nothing listening
    plan = study.plan_study(
        paths=["rose"], algorithms=["sde"], runs=0, points=3, out=tmp_path / "s", progress=False, scheduler=address
    )
    start = time.perf_counter()
    with pytest.raises(InputError) as caught:
        study.run_plan(plan)
    assert time.perf_counter() - start < study.engine.CONNECT_TIMEOUT + 5
    message = str(caught.value)
    assert address in message and f"within {study.engine.CONNECT_TIMEOUT:.0f} s" in message, message
    assert caught.value.name == "scheduler"


def test_the_paper_study_refuses_more_jobs_than_the_cap_naming_it(tmp_path: Path) -> None:
    with pytest.raises(InputError, match=r"4 paths x \(5 \+ 10000 runs\) = 40020 jobs, .*coopik.study.jobs.MAX_JOBS"):
        study.plan_study(runs=10_000, points=3, out=tmp_path / "s")
    assert not (tmp_path / "s").exists()


@pytest.mark.parametrize("workers", [0, True, 1.5, "2"])
def test_a_shared_local_cluster_refuses_bad_workers_before_it_starts(workers) -> None:
    with pytest.raises(InputError) as caught:
        with study.local_cluster(workers):
            raise AssertionError("a cluster started")
    assert caught.value.name == "workers"
