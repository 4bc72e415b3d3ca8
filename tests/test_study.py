"""Tests of coopik.study: a tiny study runs, writes its files, and a second call skips it all."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import coopik
from coopik import study
from coopik.exceptions import CoopikError

PATHS = ["sinusoidal", "rose"]
BASELINE = "cfpso" if "cfpso" in coopik.optimizers.names() else "de"
ALGORITHMS = ["sde", BASELINE]
M, RUNS = 5, 2


def summaries(out: Path) -> dict[Path, int]:
    return {p: p.stat().st_mtime_ns for p in sorted(out.rglob("summary.json"))}


@pytest.fixture(scope="module")
def tiny(tmp_path_factory) -> tuple[Path, int]:
    out = tmp_path_factory.mktemp("study")
    status = study.run_study(paths=PATHS, algorithms=ALGORITHMS, runs=RUNS, points=M, seed=3, workers=1,
                             out=out, progress=False)  # fmt: skip
    return out, status


def test_constants() -> None:
    assert study.STUDY_PATHS == ("sinusoidal", "circular", "trapezoidal", "rose")
    assert study.PART1_ALGORITHMS == ("sde", "cfpso", "fpa", "kabc", "hybrid")
    h, q = np.pi / 2, np.pi / 4
    assert np.allclose(study.PART1_X0, [0, 0, 0, 0, h, -h, h, 0, 0, -0.5, 0, 0, h, -h, h, 0])
    assert np.allclose(study.PART2_X0, [0, 0, 0, 0, q, q, q, 0, 0, -0.5, 0, 0, q, q, q, 0])


def test_tiny_study_writes_every_job_and_the_report(tiny) -> None:
    out, status = tiny
    assert status in (0, 1)
    for a in ALGORITHMS:
        for p in PATHS:
            result = coopik.TrackingResult.load(out / "part1" / a / p)
            assert result.completed == M and result.algorithm == a
            assert np.allclose(result.x0, study.PART1_X0)
    for p in PATHS:
        seeds = [coopik.TrackingResult.load(out / "part2" / p / f"run_{i:02d}").seed for i in (1, 2)]
        assert seeds == [3, 4]  # seed + i - 1
        assert np.allclose(coopik.TrackingResult.load(out / "part2" / p / "run_01").x0, study.PART2_X0)
    report = {p.name for p in out.iterdir() if p.is_file()}
    assert report == {
        "study.json", "table2.md", "part2_runs.md", "fig06_position_error.png", "fig07_motion_error.png",
        "fig08_time_per_point.png", "fig09_paths_xy_sde.png", "fig10_paths_3d_sde.png",
        "fig11_joints_mm1_sde.png", "fig12_joints_mm2_sde.png", "fig13_runs_overlay_sde.png",
    } | ({"fig11_joints_mm1_cfpso.png", "fig12_joints_mm2_cfpso.png"} if BASELINE == "cfpso" else set())  # fmt: skip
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
    again = study.run_study(paths=PATHS, algorithms=ALGORITHMS, runs=RUNS, points=M, seed=3, workers=1,
                            out=out, progress=False)  # fmt: skip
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
    assert [j.name for j in jobs] == ["part1 fpa/circular", "part1 sde/circular", "part2 sde/circular/run_01",
                                      "part2 sde/circular/run_02", "part2 sde/circular/run_03"]  # fmt: skip
    assert jobs[0].folder == str(tmp_path / "part1" / "fpa" / "circular")
    assert jobs[-1].folder == str(tmp_path / "part2" / "circular" / "run_03") and jobs[-1].seed == 9


@pytest.mark.parametrize("kwargs", [
    {"paths": ["spiral"]}, {"algorithms": ["nope"]}, {"runs": -1}, {"points": 1}, {"workers": 0},
])  # fmt: skip
def test_bad_input_is_refused_before_any_work(kwargs, tmp_path: Path) -> None:
    args = {"paths": ["rose"], "algorithms": ["sde"], "runs": 0, "points": 3, "workers": 1,
            "out": tmp_path / "s", "progress": False} | kwargs  # fmt: skip
    with pytest.raises(CoopikError):
        study.run_study(**args)
    assert not (tmp_path / "s").exists()
