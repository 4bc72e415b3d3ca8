"""The Dask engine of a study: a LocalCluster or a given scheduler, the jobs submitted, retried and collected.

Jobs run on Dask's ``distributed`` scheduler: a :class:`distributed.LocalCluster` of one
single-threaded worker process per CPU by default, or any cluster given by its scheduler's
address. A worker that dies mid-job loses only that job's unsaved work: the scheduler runs
the job again on another worker, and a job that raises is retried (``RETRIES``) as well. Each
result is written into its job's folder as it arrives, so an interrupt (Ctrl+C) keeps every
job finished so far; the cluster is closed on the way out. Studies run one after another can
share one LocalCluster instead (:func:`local_cluster`): its workers import coopik and load its
compiled kernels once, not once per study.
"""

from __future__ import annotations

import os
import uuid
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from coopik._core.extras import require
from coopik.exceptions import CoopikError, InputError
from coopik.study.jobs import Job
from coopik.study.results import store_files
from coopik.study.worker import run_work

__all__ = [
    "RETRIES",
    "CONNECT_TIMEOUT",
    "WORKER_WAIT",
    "SCHEMES",
    "check_engine",
    "scheduler_host_port",
    "local_cluster",
    "execute",
]

RETRIES = 2  # a job that raises (other than a CoopikError, which would only raise again) is run again this often
CONNECT_TIMEOUT = 10.0  # [s] to reach a scheduler given by --scheduler
SCHEMES = ("tcp", "tls", "ws", "wss", "ucx")  # Dask's address schemes a scheduler on another machine can have
WORKER_WAIT = 120.0  # [s] for a first worker to join that scheduler
# while a LocalCluster of a study lives (its nannies pass the config on to every worker they start):
# no statistical profiler waking each worker every 10 ms to walk the job's stack
_QUIET_WORKERS = {"distributed.worker.profile.enabled": False}


def check_engine(workers, scheduler) -> None:
    """Refuse a bad ``workers`` or ``scheduler``, or both at once.

    Raises:
        InputError: naming the argument at fault.
    """
    from coopik.run.batch import check_workers  # here: planning a study imports the solvers anyway

    check_workers(workers)
    if scheduler is not None:
        scheduler_host_port(scheduler)
    if scheduler is not None and workers is not None:
        raise InputError(
            "workers sizes the LocalCluster, and a scheduler brings its own workers: give one of them",
            name="scheduler",
        )


def scheduler_host_port(scheduler: Any) -> tuple[str, str, int]:
    """``(scheme, host, port)`` of a Dask scheduler's address such as ``tcp://10.0.0.5:8786`` (no scheme: tcp).

    Raises:
        InputError: the address is not text, names another scheme (an ``http://`` address is a
            dashboard, not a scheduler) or has no host and port.
    """
    example = "such as tcp://10.0.0.5:8786"
    if not isinstance(scheduler, str) or not scheduler.strip():
        raise InputError(f"scheduler must be a Dask scheduler address {example}, got {scheduler!r}", name="scheduler")
    scheme, sep, rest = scheduler.strip().rpartition("://")
    scheme = scheme if sep else "tcp"
    if scheme not in SCHEMES:
        hint = " (an http:// address is a dashboard; the scheduler listens on tcp://, port 8786 by default)"
        raise InputError(
            f"scheduler {scheduler!r}: unknown scheme {scheme!r}; expected one of {', '.join(SCHEMES)}"
            + (hint if scheme.startswith("http") else ""),
            name="scheduler",
        )
    host, _, port = rest.rpartition(":")
    if not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise InputError(
            f"scheduler {scheduler!r}: expected {scheme}://HOST:PORT with a port in 1..65535, {example}",
            name="scheduler",
        )
    return scheme, host.strip("[]"), int(port)


def _reachable(scheduler: str) -> None:
    """Refuse a scheduler that does not answer within :data:`CONNECT_TIMEOUT`, before Dask tries it.

    A failed ``distributed.Client`` lingers and, at exit, prints a traceback of its own close
    timing out; a plain connection tells the same without leaving one behind.
    """
    import socket

    scheme, host, port = scheduler_host_port(scheduler)
    if scheme == "ucx":  # every other scheme (tls, ws, wss) runs over a TCP connection
        return
    try:
        with socket.create_connection((host, port), timeout=CONNECT_TIMEOUT):
            pass
    except OSError as err:
        reason = "no answer" if isinstance(err, TimeoutError) else (err.strerror or str(err))
        raise InputError(
            f"cannot reach the Dask scheduler at {scheduler} within {CONNECT_TIMEOUT:.0f} s ({reason}); "
            "is it running, and is the address the scheduler's (tcp://HOST:8786 by default)?",
            name="scheduler",
        ) from None


def _start_local_cluster(workers: int):
    """A study's LocalCluster of ``workers`` processes.

    One thread each (a job is one long compiled computation), no dashboard, and the scheduler's
    HTTP endpoints (health, metrics) on a free local port.
    """
    import logging

    from distributed import LocalCluster

    return LocalCluster(
        n_workers=workers,
        threads_per_worker=1,
        processes=True,
        dashboard_address=None,
        scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
        silence_logs=logging.ERROR,
    )


@contextmanager
def local_cluster(workers: int | None = None) -> Iterator[str]:
    """A LocalCluster as a study starts its own, for several studies in a row; yields its scheduler's address.

    A study given ``workers`` starts a LocalCluster and closes it when it is done, and its
    worker processes import coopik and load its compiled kernels before their first job (a
    second or two of CPU each). Studies given this address as their ``scheduler`` share one
    cluster, which does that once:

    >>> with local_cluster(workers=2) as scheduler:  # doctest: +SKIP
    ...     run_study(out="results/study", scheduler=scheduler)
    ...     run_study_file("examples/studies/sde_F_CR_sweep.yaml", scheduler=scheduler)

    Args:
        workers: single-threaded worker processes (default: one per CPU).

    Raises:
        InputError: ``workers`` is not an integer >= 1 (or None).
    """
    from coopik.run.batch import check_workers

    check_workers(workers)
    require("distributed", "study", "studies (Dask)")
    import dask

    with dask.config.set(_QUIET_WORKERS), _start_local_cluster(workers or os.cpu_count() or 1) as cluster:
        yield cluster.scheduler_address


class _Engine:
    """A Dask client on a new LocalCluster (``workers`` processes) or on the scheduler at ``scheduler``."""

    def __init__(self, workers: int, scheduler: str | None):
        require("distributed", "study", "studies (Dask)")
        from distributed import Client

        self.cluster = self.client = self._config = None
        if scheduler:
            _reachable(scheduler)
            try:
                self.client = Client(scheduler, timeout=CONNECT_TIMEOUT)
            except (OSError, TimeoutError) as err:
                raise InputError(f"cannot reach the Dask scheduler at {scheduler}: {err}", name="scheduler") from None
            except (TypeError, ValueError) as err:  # e.g. tls:// without a security configuration
                raise InputError(
                    f"cannot connect to the Dask scheduler at {scheduler}: {err}", name="scheduler"
                ) from None
            try:
                self.client.wait_for_workers(1, timeout=WORKER_WAIT)
            except TimeoutError:
                self.client.close()
                raise CoopikError(
                    f"no worker joined the Dask scheduler at {scheduler} within {WORKER_WAIT:.0f} s"
                ) from None
            self.where = scheduler
        else:
            import dask

            self._config = dask.config.set(_QUIET_WORKERS)
            self._config.__enter__()
            try:
                self.cluster = _start_local_cluster(workers)
                self.client = Client(self.cluster)
            except BaseException:
                self.close()
                raise
            self.where = "LocalCluster"
        self.workers = len(self.client.nthreads())

    def close(self) -> None:
        try:
            if getattr(self, "client", None) is not None:
                self.client.close()
        finally:
            try:
                if self.cluster is not None:
                    self.cluster.close()
            finally:
                if getattr(self, "_config", None) is not None:
                    self._config.__exit__(None, None, None)
                    self._config = None


def _bar(total: int, initial: int, enabled: bool):
    if not enabled:
        return None
    from tqdm.auto import tqdm

    return tqdm(total=total, initial=initial, desc="study", unit="job", dynamic_ncols=True)


def _prefix(job: Job) -> dict[str, bytes] | None:
    from coopik.run.result_files import RUN_FILES

    folder = Path(job.folder)
    return {name: (folder / name).read_bytes() for name in RUN_FILES if (folder / name).is_file()}


def execute(
    jobs: list[Job], status: dict[int, str], workers: int, scheduler: str | None, progress: bool
) -> tuple[list[dict], list[tuple[Job, str]], dict, dict]:
    """Run the jobs that are not complete (``status[id(job)]``) on Dask and write each one's folder as it arrives.

    Args:
        jobs: the study's jobs.
        status: :func:`~coopik.study.job_status` of each job, by ``id(job)``.
        workers: worker processes of the LocalCluster (ignored with ``scheduler``).
        scheduler: the address of a running Dask scheduler, or None for a LocalCluster.
        progress: show one progress bar over the jobs (on stderr).

    Returns:
        ``(outcomes, failures, engine, stored)``: what happened per job (for study.json), the
        jobs that failed with their errors, where they ran, and the results written, by ``id(job)``.
    """
    outcomes: list[dict] = []
    failures: list[tuple[Job, str]] = []
    stored: dict[int, Any] = {}
    todo = [j for j in jobs if status[id(j)] != "complete"]
    outcomes += [{"job": j.name, "status": "skipped", "wall_time": 0.0} for j in jobs if status[id(j)] == "complete"]
    engine_info = {"scheduler": scheduler or "LocalCluster", "workers": 0}
    if not todo:
        return outcomes, failures, engine_info, stored

    from distributed import as_completed
    from distributed.scheduler import KilledWorker

    bar = engine = None
    try:
        engine = _Engine(workers, scheduler)
        engine_info = {"scheduler": engine.where, "workers": engine.workers}
        bar = _bar(len(jobs), len(jobs) - len(todo), progress)
        token = uuid.uuid4().hex[:8]  # keys unique on a shared scheduler, where another study may run
        futures = {}
        for i, job in enumerate(todo):
            resumed = status[id(job)] == "partial"
            work = job.inputs() | {
                "algorithm": job.algorithm,
                "seed": job.seed,
                "prefix": _prefix(job) if resumed else None,
            }
            key = f"coopik-job-{token}-{i:04d}"
            # earlier jobs first (the slow ones lead); a job that raises is run again, and one whose
            # worker dies is run again by the scheduler (up to distributed.scheduler.allowed-failures)
            future = engine.client.submit(run_work, work, key=key, retries=RETRIES, priority=len(todo) - i, pure=False)
            futures[future] = (job, key, resumed)
        for future in as_completed(futures):
            job, key, resumed = futures[future]
            if future.status == "error":
                error = future.exception()
                if isinstance(error, KilledWorker):
                    failures.append((job, f"its workers died {error.allowed_failures + 1} times running it"))
                elif isinstance(error, CoopikError):
                    failures.append((job, f"{type(error).__name__}: {error}"))
                else:
                    raise error  # a bug, not bad input: say so at once
            elif future.status == "cancelled":
                failures.append((job, "cancelled by the Dask scheduler"))
            else:
                done = future.result()
                if "error" in done:
                    failures.append((job, done["error"]))
                else:
                    try:
                        result = store_files(Path(job.folder), done["files"])
                    except CoopikError as err:
                        failures.append((job, f"{type(err).__name__}: {err}"))
                    else:
                        stored[id(job)] = result
                        outcomes.append(
                            {
                                "job": job.name,
                                "status": "resumed" if resumed else "ran",
                                "wall_time": done["wall_time"],
                                "solve_time": float(np.sum(result.time)),
                                "missed": int((~result.found).sum()),
                                "worker": done["worker"],
                                "host": done["host"],
                                "pid": done["pid"],
                                "key": key,
                            }
                        )
            future.release()
            if bar is not None:
                bar.set_postfix_str(job.name, refresh=False)
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()
        if engine is not None:
            engine.close()
    return outcomes, failures, engine_info, stored
