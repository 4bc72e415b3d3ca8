"""What a user waits for: ``coopik track`` on a long and a short path, and ``coopik --help``.

1. **Long path against short path.** Two copies of ``examples/tasks/precise_circle.yaml`` (the
   youBot pair on the paper's circle, ``hybrid``) with ``points: 20000`` and ``points: 200``,
   written to a temporary folder, each run as a user runs it: ``coopik track TASK``, a
   subprocess with the default outputs (CSV, summary, plots, ``animation.html``). A first run
   of each fills numba's cache and the operating system's file cache; then ``--runs`` (3) runs
   of each, short and long in turn, are timed and their medians compared. The target:
   20,000 points in at most 1.5 × the time of 200, i.e. solving and writing results cost little
   beside start-up.
2. **``coopik --help``**: the median of 5 runs, against 0.3 s (the CLI must not load numba,
   Pinocchio or matplotlib to print its usage).

It prints PASS/MISS lines; it asserts nothing. Run:  python benchmarks/bench_io.py
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[1]
TASK = REPO / "examples" / "tasks" / "precise_circle.yaml"
RATIO_GOAL = 1.5  # long-path time / short-path time
HELP_GOAL = 0.3  # [s] median time of `coopik --help`


def verdict(ok: bool) -> str:
    return "PASS" if ok else "MISS"


def load() -> str:
    one, five, _ = os.getloadavg()
    return f"load average {one:.2f} (1 min), {five:.2f} (5 min) on {os.cpu_count()} cores"


def coopik_command() -> str:
    """The ``coopik`` console script of this interpreter's environment, as a user's shell finds it."""
    script = Path(sys.executable).with_name("coopik")
    found = str(script) if script.exists() else shutil.which("coopik")
    if found is None:
        sys.exit("bench_io: no `coopik` command; install the project first (pip install -e .)")
    return found


def write_task(folder: Path, points: int) -> Path:
    """precise_circle.yaml with ``points`` path points and ``hybrid``, in ``folder``."""
    spec = yaml.safe_load(TASK.read_text())
    spec["task"]["path"] = {"type": "circular", "points": points}
    spec.setdefault("solver", {})["algorithm"] = "hybrid"
    spec["output"] = {"dir": "unused"}  # every run names its own folder with --out
    path = folder / f"circle_{points}.yaml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return path


def run(command: list[str]) -> tuple[float, subprocess.CompletedProcess]:
    start = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True)
    return time.perf_counter() - start, done


def track(coopik: str, task: Path, out: Path) -> float:
    """Wall time [s] of ``coopik track task --out out``; exits on an unexpected status."""
    seconds, done = run([coopik, "track", str(task), "--out", str(out)])
    if done.returncode not in (0, 1):  # 1: solved, with points below tolerance (reported)
        sys.exit(f"bench_io: coopik track {task.name} exited {done.returncode}:\n{done.stderr[-2000:]}")
    return seconds


def folder_size(folder: Path) -> int:
    return sum(p.stat().st_size for p in folder.rglob("*") if p.is_file())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--long", type=int, default=20_000, help="points of the long path")
    parser.add_argument("--short", type=int, default=200, help="points of the short path")
    parser.add_argument("--runs", type=int, default=3, help="timed runs of each task after a first one")
    parser.add_argument("--help-runs", type=int, default=5, help="runs of `coopik --help`")
    args = parser.parse_args()

    coopik = coopik_command()
    print(f"command: {' '.join(sys.argv)}")
    print(f"coopik:  {coopik}")
    print(f"start:   {load()}")
    with tempfile.TemporaryDirectory(prefix="coopik-bench-io-") as tmp:
        folder = Path(tmp)
        tasks = {points: write_task(folder, points) for points in (args.short, args.long)}
        first = {points: track(coopik, task, folder / f"out_{points}_first") for points, task in tasks.items()}
        runs: dict[int, list[float]] = {points: [] for points in tasks}
        for r in range(args.runs):  # short and long in turn, so that a busier moment costs both
            for points, task in tasks.items():
                runs[points].append(track(coopik, task, folder / f"out_{points}_{r}"))
        times = {points: statistics.median(seconds) for points, seconds in runs.items()}
        for points in tasks:
            size = folder_size(folder / f"out_{points}_0") / 1e6
            spread = ", ".join(f"{t:.2f}" for t in runs[points])
            print(
                f"track {points:>6} points: median {times[points]:5.2f} s of {args.runs} ({spread}; "
                f"first run {first[points]:.2f} s), wrote {size:.1f} MB"
            )
        ratio = times[args.long] / times[args.short]
        print(
            f"{verdict(ratio <= RATIO_GOAL)}  {args.long} points take {ratio:.2f} x the time of {args.short} "
            f"(goal <= {RATIO_GOAL})"
        )

    helps = []
    for _ in range(args.help_runs):
        seconds, done = run([coopik, "--help"])
        if done.returncode != 0:
            sys.exit(f"bench_io: coopik --help exited {done.returncode}:\n{done.stderr}")
        helps.append(seconds)
    median = statistics.median(helps)
    print(f"coopik --help: median {median:.3f} s of {len(helps)} (min {min(helps):.3f} s, max {max(helps):.3f} s)")
    print(f"{verdict(median <= HELP_GOAL)}  coopik --help in {median:.3f} s (goal <= {HELP_GOAL} s)")
    print(f"end:     {load()}")


if __name__ == "__main__":
    main()
