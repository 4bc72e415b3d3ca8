"""Tests of coopik.report: the side-by-side tables and that every plot writes a PNG."""

from __future__ import annotations

import types
from pathlib import Path

import numpy as np
import pytest

from coopik import paper, report

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
JOINTS = [
    f"mm{r}_{j}" for r in (1, 2) for j in ("base_x", "base_y", "base_theta", *(f"arm_joint_{i}" for i in range(1, 6)))
]


def fake_result(m: int = 20, rms: float = 1e-4, algorithm: str = "sde", seed: int = 0) -> types.SimpleNamespace:
    """A stand-in tracking result whose position errors have exactly the RMS ``rms`` for both arms."""
    rng = np.random.default_rng(seed)
    s = np.linspace(0.0, 1.0, m)
    path = np.stack([0.3 + 0.6 * s, 0.15 * np.sin(4 * np.pi * s), np.full(m, 0.35)], axis=1)
    relative = np.array([[0.0, -0.5, 0.0]])
    targets = np.concatenate([path[:, None], path[:, None] + relative[None]], axis=1)
    errors = np.full((m, 2), rms)
    x = np.cumsum(rng.normal(0.0, 0.01, (m, 16)), axis=0)
    return types.SimpleNamespace(
        algorithm=algorithm,
        seed=seed,
        path=path,
        relative=relative,
        targets=targets,
        positions=targets + rng.normal(0.0, rms / 2, targets.shape),
        errors=errors,
        x=x,
        motion=np.abs(rng.normal(0.01, 0.002, m)),
        time=np.abs(rng.normal(0.02, 0.002, m)),
        generations=np.full(m, 400),
        found=np.ones(m, dtype=bool),
        tolerance=1e-4,
        joint_names=list(JOINTS),
        end_effectors=["mm1_tool", "mm2_tool"],
    )


PATHS = ("sinusoidal", "rose")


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


def assert_png(file: Path) -> None:
    assert file.is_file() and file.stat().st_size > 1000
    assert file.read_bytes()[:8] == PNG_MAGIC


@pytest.mark.parametrize("plot", [report.plot_position_error, report.plot_motion_error, report.plot_time])
def test_box_plots_write_png(plot, results, tmp_path: Path) -> None:
    assert_png(plot(results, tmp_path / "box.png"))


@pytest.mark.parametrize("plot", [report.plot_paths_xy, report.plot_paths_3d, report.plot_joints])
def test_path_and_joint_plots_write_png(plot, results, tmp_path: Path) -> None:
    assert_png(plot(results["sde"], tmp_path / "sub" / "fig.png"))  # creates the folder


def test_joint_plot_of_the_second_robot(results, tmp_path: Path) -> None:
    assert_png(report.plot_joints(results["cfpso"], tmp_path / "mm2.png", robot=1))


def test_runs_overlay_writes_png(runs, tmp_path: Path) -> None:
    assert_png(report.plot_runs_overlay(runs, tmp_path / "overlay.png"))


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
