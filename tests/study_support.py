"""Helpers of the coopik.study tests: two saved runs compared number for number, and a Dask scheduler in this process."""

from __future__ import annotations

import csv
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

# the solve time differs from run to run, and the row checksum covers it
TIMED = ("time", "crc32")


def rows(file: Path, skip: tuple[str, ...] = ()) -> list[list[str]]:
    """A CSV file's rows (the header first), without the columns ``skip``."""
    with open(file) as f:
        table = list(csv.reader(f))
    keep = [i for i, h in enumerate(table[0]) if h not in skip]
    return [[r[i] for i in keep] for r in table]


def same_run(a: Path, b: Path) -> None:
    """Equal numbers: trajectory.csv whole, metrics.csv but the solve time (and the row checksum covering it)."""
    assert rows(a / "trajectory.csv") == rows(b / "trajectory.csv"), a
    assert rows(a / "metrics.csv", TIMED) == rows(b / "metrics.csv", TIMED), a


def same_study(a: Path, b: Path) -> list[Path]:
    """Two study folders hold the same job folders with the same numbers; returns the folders (relative)."""
    folders = sorted(p.parent.relative_to(a) for p in a.rglob("summary.json"))
    assert folders == sorted(p.parent.relative_to(b) for p in b.rglob("summary.json"))
    for rel in folders:
        same_run(a / rel, b / rel)
    return folders


@contextmanager
def scheduler_here() -> Iterator[str]:
    """The address of a LocalCluster of one worker thread in this process, for studies given ``scheduler=``.

    Its jobs run on the kernels this process has loaded (or loads once for all its studies),
    where a study's own LocalCluster starts a worker process that imports coopik and loads
    them again (~2 s of CPU a study). One thread: as a study's own workers. The address is a
    tcp:// one, as a study's ``scheduler`` must be.
    """
    import logging

    import dask
    import distributed

    # as the study's own LocalCluster: no statistical profiler walking the job's stack every 10 ms
    with dask.config.set({"distributed.worker.profile.enabled": False}):
        with distributed.LocalCluster(
            n_workers=1,
            threads_per_worker=1,
            processes=False,
            protocol="tcp",
            host="127.0.0.1",
            dashboard_address=None,
            scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},  # as the study's own LocalCluster
            silence_logs=logging.ERROR,
        ) as cluster:
            yield cluster.scheduler_address
