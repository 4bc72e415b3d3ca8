"""The README's test command on a fresh clone, run twice in a row, alone or beside a CPU load.

Issue 19 asks that ``pip install -e ".[test]" && pytest -q`` pass on a fresh clone in at most
4 minutes, and twice in a row under a concurrent CPU load of 2. This script does that:

1. clones the repository's HEAD into a new folder and installs it as the README says, in a
   new venv (pip's download cache is used; nothing of this checkout's venv);
2. starts ``--load`` processes that spin on the CPU (``while True: pass``);
3. runs ``pytest -q`` in the clone ``--runs`` times, one after another, and prints each run's
   wall time, its CPU time (the test processes and their children) and its status;
4. stops the load and removes the clone (``--keep`` leaves it).

numba's kernel cache lives in the user's cache folder, which a fresh clone would share with
the checkouts before it; by default the runs get a new, empty one (``XDG_CACHE_HOME`` in the
clone), so the first run compiles every kernel as on a fresh machine and the second loads
them. ``--warm-cache`` keeps the user's.

Run:  python benchmarks/bench_suite.py [--load 2] [--runs 2] [--limit 240]
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from timing import machine_lines

REPO = Path(__file__).resolve().parents[1]
SPIN = "while True:\n    pass\n"


def _run(argv: list[str], cwd: Path, env: dict[str, str]) -> tuple[int, float, float, str]:
    """``(exit status, wall [s], CPU [s] of it and its children, last line of its output)``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run(argv, cwd=cwd, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    lines = [line for line in (done.stdout + done.stderr).splitlines() if line.strip()]
    return done.returncode, wall, cpu, lines[-1] if lines else ""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--load", type=int, default=2, help="processes spinning on the CPU meanwhile (default 2)")
    parser.add_argument("--runs", type=int, default=2, help="pytest runs in a row (default 2)")
    parser.add_argument("--limit", type=float, default=240.0, help="the time a run may take [s] (default 240)")
    parser.add_argument("--warm-cache", action="store_true", help="keep the user's numba cache (default: a new one)")
    parser.add_argument("--keep", action="store_true", help="leave the clone in place")
    args = parser.parse_args()
    for line in machine_lines(f"load {args.load}, {args.runs} run(s), limit {args.limit:g} s"):
        print(line)
    head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=REPO, capture_output=True, text=True)
    print(f"commit {head.stdout.strip()}")
    folder = Path(tempfile.mkdtemp(prefix="coopik-suite-"))
    clone = folder / "coopik"
    spinners: list[subprocess.Popen] = []
    try:
        subprocess.run(["git", "clone", "-q", str(REPO), str(clone)], check=True)
        subprocess.run([sys.executable, "-m", "venv", str(clone / ".venv")], check=True)
        python = str(clone / ".venv" / "bin" / "python")
        start = time.perf_counter()
        subprocess.run([python, "-m", "pip", "install", "-q", "-e", ".[test]"], cwd=clone, check=True)
        print(f"install: {time.perf_counter() - start:.0f} s")
        env = {k: v for k, v in os.environ.items() if not k.startswith(("NUMBA_", "PYTEST_", "VIRTUAL_ENV"))}
        env["PATH"] = os.pathsep.join([str(clone / ".venv" / "bin"), env.get("PATH", "")])
        if not args.warm_cache:
            env["XDG_CACHE_HOME"] = str(folder / "cache")
        spinners = [subprocess.Popen([sys.executable, "-c", SPIN]) for _ in range(args.load)]
        walls = []
        for run in range(1, args.runs + 1):
            status, wall, cpu, last = _run([str(clone / ".venv" / "bin" / "pytest"), "-q"], clone, env)
            walls.append(wall)
            verdict = "PASS" if status == 0 and wall <= args.limit else "MISS"
            print(f"run {run}: {wall:6.1f} s wall, {cpu:6.1f} s CPU, exit {status}: {last}  {verdict}")
        print(f"slowest: {max(walls):.1f} s (limit {args.limit:g} s)")
    finally:
        for spinner in spinners:
            spinner.kill()
            spinner.wait()
        if args.keep:
            print(f"clone kept: {clone}")
        else:
            shutil.rmtree(folder, ignore_errors=True)


if __name__ == "__main__":
    main()
