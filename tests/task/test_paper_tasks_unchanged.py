"""The paper's tasks, with their explicit ``collision: false``, write the numbers they wrote before collision was on by default.

The digests were taken from ``coopik track examples/tasks/<task>.yaml --points 5`` at commit
c811391 (before collision avoidance was on by default): the bytes of ``trajectory.csv``, and
of ``metrics.csv`` without its ``time`` and ``crc32`` columns (the wall time differs per run).
Five points of a whole path are steps far larger than the default allowed step, so the copy
tracked here judges no continuity (``max_step: false``), as nothing did at c811391; the paper's
200-point tasks have no jump (their largest joint step is 0.011).
"""

from __future__ import annotations

import csv
import hashlib
from pathlib import Path

import pytest
import yaml

from coopik.cli import commands as cli
from coopik.task import load_task

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "tasks"
BEFORE = {  # task: (trajectory.csv, metrics.csv less time and crc32), sha256
    "circular": (
        "b8b8b0e61064a98962af882d83e33f0e4937e77c9ac94e82e2c4234ac1e88b5f",
        "3a7844ecdb81f929a8361bb280e8e6d6cb87fb767b1ba17ec72b71fdc586cc6a",
    ),
    "sinusoidal": (
        "dfbd52eca38e8bc57ee42d757b1b08d57dd9c2fdac798a8b6951da92e9193cc3",
        "3f59e6319148214fc624b014b1ec8ef0b7f9db2658f58c470dc0fff1e80667bd",
    ),
    "rose": (
        "70b43a89d60f9b7fe0bd5a9da11866902c91698d4935a4a940c619f37638c109",
        "823e3d1acbc0d1f572ca1fb13bcd74919e5657b90a583b9163bf469493de9724",
    ),
    "trapezoidal": (
        "e7b61573f3c1180fec2bf5013997b3e8615ce80cb9c21a313aa776fbb54d862b",
        "6fc8203716c5c2532d00ea691f8662c6b1181980c9caf7d8334f061b9a0050ae",
    ),
}


def _digests(folder: Path) -> tuple[str, str]:
    trajectory = hashlib.sha256((folder / "trajectory.csv").read_bytes()).hexdigest()
    with open(folder / "metrics.csv", newline="") as f:
        rows = list(csv.reader(f))
    keep = [i for i, name in enumerate(rows[0]) if name not in ("time", "crc32")]
    metrics = "\n".join(",".join(row[i] for i in keep) for row in rows)
    return trajectory, hashlib.sha256(metrics.encode()).hexdigest()


@pytest.mark.parametrize("name", sorted(BEFORE))
def test_the_papers_task_says_collision_false(name):
    assert load_task(EXAMPLES / f"{name}.yaml").task.collision is False


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(BEFORE))
def test_the_papers_task_writes_the_same_bytes_as_before(name, tmp_path):
    out = tmp_path / name
    data = yaml.safe_load((EXAMPLES / f"{name}.yaml").read_text())
    data.pop("output")
    data["task"]["max_step"] = False
    task = tmp_path / f"{name}.yaml"
    task.write_text(yaml.safe_dump(data))
    args = [str(task), "--points", "5", "--out", str(out), "--no-html", "--no-plots"]
    status = cli.main(["track", *args, "--no-progress"])
    assert status == 0
    assert _digests(out) == BEFORE[name]
