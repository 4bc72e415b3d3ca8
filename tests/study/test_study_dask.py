"""A study on a real Dask cluster (``dask scheduler`` + two ``dask worker`` processes, each in its own
folder), one worker SIGKILLed part-way through: the study still completes, with the numbers of an
undisturbed run, and the killed worker's job is run again on the other worker."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
import traceback
from pathlib import Path

import pytest

distributed = pytest.importorskip("distributed")

from study_support import same_study  # noqa: E402

from coopik import study  # noqa: E402
from coopik.cli.commands import main  # noqa: E402

ARGS = ["--paths", "circular", "--algorithms", "sde", "hybrid", "--runs", "1", "--points", "40"]
JOBS = 3  # sde and hybrid on the circle, and one SDE run: two left for the two workers once the first is done
START_TIMEOUT = 40.0  # [s] for the scheduler file and both workers
STUDY_TIMEOUT = 60.0  # [s] for each study


def _dask() -> list[str]:
    beside = Path(sys.executable).parent / "dask"
    found = str(beside) if beside.is_file() else shutil.which("dask")
    if found is None:
        pytest.skip("the dask command (from the distributed package) is not installed")
    return [found]


def _until(what: str, condition, timeout: float, logs: list[Path], step: float = 0.05):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = condition()
        if value:
            return value
        time.sleep(step)
    raise AssertionError(f"timed out after {timeout:.0f} s waiting for {what}\n" + _tails(logs))


def _tails(logs: list[Path]) -> str:
    out = []
    for log in logs:
        text = log.read_text(errors="replace") if log.is_file() else "(no log)"
        out.append(f"--- {log.name} ---\n" + "\n".join(text.splitlines()[-25:]))
    return "\n".join(out)


def _complete(out: Path) -> int:
    count = 0
    for summary in out.rglob("summary.json"):
        try:
            count += json.loads(summary.read_text()).get("status") == "complete"
        except ValueError:
            pass  # being replaced right now
    return count


def test_a_worker_killed_mid_study_loses_nothing(tmp_path: Path, monkeypatch) -> None:
    dask = _dask()
    out = tmp_path / "out"
    procs: dict[str, subprocess.Popen] = {}
    logs: list[Path] = []
    monitor = None

    def start(name: str, argv: list[str]) -> None:
        folder = tmp_path / name
        folder.mkdir()
        log = folder / f"{name}.log"
        logs.append(log)
        with open(log, "w") as f:  # the child keeps its own descriptor
            procs[name] = subprocess.Popen(argv, cwd=folder, stdout=f, stderr=subprocess.STDOUT, start_new_session=True)

    try:
        scheduler_file = tmp_path / "scheduler.json"
        start(
            "scheduler",
            dask
            + [
                "scheduler",
                "--host",
                "127.0.0.1",
                "--port",
                "0",
                "--no-dashboard",
                "--scheduler-file",
                str(scheduler_file),
            ],
        )
        _until(
            "the scheduler file",
            lambda: scheduler_file.is_file() and scheduler_file.stat().st_size,
            START_TIMEOUT,
            logs,
        )
        address = json.loads(scheduler_file.read_text())["address"]
        for name in ("worker_a", "worker_b"):
            # no nanny: the process killed below is the worker itself, not a parent that restarts it
            start(
                name,
                dask
                + [
                    "worker",
                    address,
                    "--name",
                    name,
                    "--nthreads",
                    "1",
                    "--nworkers",
                    "1",
                    "--no-nanny",
                    "--no-dashboard",
                    "--local-directory",
                    str(tmp_path / name / "scratch"),
                    "--death-timeout",
                    "30",
                ],
            )
        monitor = distributed.Client(address, timeout=START_TIMEOUT)
        monitor.wait_for_workers(2, timeout=START_TIMEOUT)

        # the command, run in this process (it is only the client: the jobs run in the workers), its
        # report left out: the jobs' folders are compared below, and the report is tested in test_study.py
        monkeypatch.setattr("coopik.report.write_report", lambda *a, **k: [])
        argv = ["study", *ARGS, "--scheduler", address, "--out", str(out), "--no-progress"]
        outcome: dict = {}

        def study_command() -> None:  # what it raised is the failure's message, not just "no status"
            try:
                outcome["status"] = main(argv)
            except BaseException:  # noqa: BLE001 - reported by the asserts below
                outcome["error"] = traceback.format_exc()

        run = threading.Thread(target=study_command, daemon=True)
        run.start()
        _until("the first job", lambda: _complete(out) >= 1 or not run.is_alive(), STUDY_TIMEOUT, logs)
        assert run.is_alive(), f"the study ended before a worker could be killed: {outcome}\n" + _tails(logs)

        # kill a worker that holds a job: its job must be run again by the other one
        busy = {addr: keys for addr, keys in monitor.processing().items() if keys}
        assert busy, "no worker holds a job after the first one finished\n" + _tails(logs)
        victim_address, lost_keys = next(iter(busy.items()))
        victim = monitor.scheduler_info(n_workers=-1)["workers"][victim_address]["name"]
        procs[victim].send_signal(signal.SIGKILL)
        procs[victim].wait(timeout=10)

        run.join(timeout=STUDY_TIMEOUT)
        assert not run.is_alive(), f"the study did not finish within {STUDY_TIMEOUT:.0f} s\n" + _tails(logs)
        status = outcome.get("status")
        assert status in (0, 1), outcome.get("error", "") + _tails(logs)  # 1: an SDE point missed, listed
        assert _complete(out) == JOBS

        record = json.loads((out / "study.json").read_text())
        assert record["failures"] == [] and len(record["outcomes"]) == JOBS
        assert sorted(o["status"] for o in record["outcomes"]) == ["ran"] * JOBS
        by_key = {o["key"]: o for o in record["outcomes"]}
        retried = [by_key[k] for k in lost_keys if k in by_key]
        assert retried, (lost_keys, list(by_key))
        assert all(o["worker"] != victim_address for o in retried)  # done by the surviving worker
        assert record["scheduler"] == address

        # the same numbers as an undisturbed study, and the exit status the command chose for them: the
        # same study again on the surviving worker alone, into a folder of its own (its kernels are
        # loaded already: another worker process would import and load them again, ~2 s of CPU)
        local = tmp_path / "local"
        result = study.run_study(
            paths=["circular"],
            algorithms=["sde", "hybrid"],
            runs=1,
            points=40,
            workers=None,
            scheduler=address,
            out=local,
            progress=False,
        )
        assert result.workers == 1 and result.scheduler == address  # the killed worker is gone
        assert (1 if result.missed else 0) == status and result.failures == [] and result.ran == JOBS
        assert len(same_study(out, local)) == JOBS
    finally:
        if monitor is not None:
            monitor.close()
        # the workers first, the scheduler last: a worker told to stop while its scheduler is gone
        # tries to reach it for its goodbye until it is killed (a 10 s wait here)
        for proc in reversed(procs.values()):
            if proc.poll() is None:
                try:
                    os.killpg(proc.pid, signal.SIGTERM)
                except ProcessLookupError:
                    pass
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait(timeout=10)


@pytest.mark.slow
def test_a_worker_of_the_default_local_cluster_killed_mid_job_has_its_job_run_again(
    tmp_path: Path, monkeypatch
) -> None:
    import threading

    from coopik.study import engine as study_engine

    engines = []
    original = study_engine._Engine.__init__

    def capture(self, *args, **kwargs):  # the study's own LocalCluster, to find a busy worker in it
        original(self, *args, **kwargs)
        engines.append(self)

    monkeypatch.setattr(study_engine._Engine, "__init__", capture)
    monkeypatch.setattr("coopik.report.write_report", lambda *a, **k: [])  # tested in test_study.py
    plan = study.plan_study(
        paths=["circular"], algorithms=["sde"], runs=1, points=40, workers=2, out=tmp_path / "s", progress=False
    )
    assert plan.scheduler is None and plan.workers == 2  # the default engine: a LocalCluster
    outcome: dict = {}
    runner = threading.Thread(target=lambda: outcome.update(result=study.run_plan(plan)), daemon=True)
    runner.start()

    def busy_worker():
        if not engines or not runner.is_alive():
            return None
        return next(((a, keys) for a, keys in engines[0].client.processing().items() if keys), None)

    deadline = time.monotonic() + START_TIMEOUT
    found = None
    while found is None and time.monotonic() < deadline and runner.is_alive():
        found = busy_worker()
        time.sleep(0.05)
    assert found is not None, "no worker of the LocalCluster took a job"
    victim, lost = found
    pid = engines[0].client.run(os.getpid, workers=[victim])[victim]
    time.sleep(0.5)  # inside the job: past its start-up
    os.kill(pid, signal.SIGKILL)
    runner.join(timeout=STUDY_TIMEOUT * 2)
    assert not runner.is_alive(), "the study did not finish after its worker was killed"
    result = outcome["result"]
    assert result.failures == [] and result.ran == 2
    record = json.loads((tmp_path / "s" / "study.json").read_text())
    by_key = {o["key"]: o for o in record["outcomes"]}
    assert [k for k in lost if k in by_key], (lost, list(by_key))
    assert all(by_key[k]["pid"] != pid for k in lost if k in by_key)  # run again by a live worker
    assert _complete(tmp_path / "s") == 2
