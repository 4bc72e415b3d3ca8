"""Optional extras: the core install solves without them, and a missing one is named with its pip command."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest

from coopik._core.extras import require
from coopik.exceptions import CoopikError, MissingExtraError

# A child interpreter in which matplotlib and distributed cannot be imported, as after a bare
# `pip install coopik` (a None in sys.modules makes `import name` raise ModuleNotFoundError).
WITHOUT_EXTRAS = """\
import sys
for name in ("matplotlib", "distributed", "dask"):
    sys.modules[name] = None
"""


def _run(code: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-c", WITHOUT_EXTRAS + textwrap.dedent(code)], capture_output=True, text=True, timeout=600
    )


def test_a_missing_package_raises_missing_extra_error_naming_the_pip_command():
    with pytest.raises(MissingExtraError) as caught:
        require("coopik_no_such_package.sub", "report", "plots")
    assert isinstance(caught.value, CoopikError) and isinstance(caught.value, ImportError)
    assert caught.value.package == "coopik_no_such_package" and caught.value.extra == "report"
    assert 'pip install "coopik[report]"' in str(caught.value)


def test_an_installed_module_failing_on_another_missing_module_keeps_its_own_error(tmp_path, monkeypatch):
    (tmp_path / "coopik_broken_probe.py").write_text("import coopik_no_such_dependency\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    with pytest.raises(ModuleNotFoundError) as caught:
        require("coopik_broken_probe", "report", "plots")
    assert not isinstance(caught.value, MissingExtraError)
    assert caught.value.name == "coopik_no_such_dependency"


def test_the_report_package_without_matplotlib_names_the_report_extra():
    done = _run("""
        from coopik.exceptions import MissingExtraError
        try:
            import coopik.report
        except MissingExtraError as err:
            print(err.extra, err)
    """)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("report ") and 'pip install "coopik[report]"' in done.stdout


@pytest.mark.slow
def test_solve_ik_runs_without_matplotlib_and_distributed():
    done = _run("""
        import coopik
        from coopik import paper
        robot = coopik.CooperativeRobot.youbots()
        target = robot.positions(paper.x0(1)[None])[0, 0]
        sol = coopik.solve_ik(robot, target, paper.RELATIVE, paper.x0(1), algorithm="lm")
        print(sol.found, sorted(name for name in ("matplotlib", "distributed") if sys.modules.get(name)))
    """)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["True", "[]"]


def test_coopik_tracks_summary_prints_without_matplotlib(monkeypatch):
    """``coopik track`` prints its summary on a core install (it failed there, exit 2, once solved).

    In this process, as without the report extra: coopik.report and matplotlib unloaded, and
    matplotlib not importable (the summary must not import coopik.report, which needs it).
    """
    import types

    import numpy as np

    from coopik.cli.track import summary_table

    for name in [m for m in sys.modules if m.split(".")[0] == "matplotlib" or m.startswith("coopik.report")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    m = 3
    result = types.SimpleNamespace(
        end_effectors=["mm1_tool"],
        rms=np.array([1e-10]),
        errors=np.zeros((m, 1)),
        completed=m,
        orientation_rms=None,
        orientation_errors=None,
        clearance=None,
        tolerance=1e-9,
        found=np.ones(m, dtype=bool),
        summary=lambda: {"phases": {"local": m}},
        motion=np.zeros(m),
        x=np.zeros((m, 2)),
        max_step=np.zeros(m),
        algorithm="hybrid",
        time=np.zeros(m),
        generations=np.zeros(m),
        evaluations=np.zeros(m),
    )
    text = summary_table(result)
    assert "points found: 3/3" in text and "each point's cycles in the compiled loop" in text
    assert "matplotlib" not in {m for m in sys.modules if sys.modules[m] is not None}
