"""The first-run cost of the solvers: numba's compile of each driver, from an empty cache, then loading it.

Each repetition runs a fresh interpreter with an empty cache folder (``XDG_CACHE_HOME`` a new
temporary folder) and times, one after the other, what ``coopik track`` of a positions-only
task compiles: lm's path driver (``track_local``: ``local_track`` and the FK of the answers),
the drivers its warm-up compiles beside it (``run_local``, the checked ``solve_ik`` call), and
hybrid's global search (``sde``'s compiled loop); then a second interpreter loads the same
from that cache. It prints CPU and wall seconds per step (the machine is shared: CPU time is
the steadier figure) and the load average, min and median over the repetitions.

Run:  python benchmarks/bench_compile.py [--repeat 2]    (about a minute of CPU per repetition)
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

STEPS = ("track", "run", "checked", "sde")

_CHILD = """
import sys, time
begin = time.perf_counter(), time.process_time()
def mark(label):
    global begin
    now = time.perf_counter(), time.process_time()
    print(label, now[0] - begin[0], now[1] - begin[1], flush=True)
    begin = now
import coopik
from coopik.problem.paper_objective import ProblemSettings
from coopik.solvers.lm import LMSettings, LocalSolver, local_kernel, run_local, track_local
from coopik.solvers.population import PopulationSolver
robot = coopik.CooperativeRobot.youbots()
mark("imports+model")
x, settings, solver = robot.middle, LMSettings(), LocalSolver()
kernel = local_kernel(robot, 1e-3, settings)
p = robot.positions(x)[0]
mark("fk")
track_local(robot, p[:1], p[1:] - p[0], x, kernel, solver.point_seeds(0, 1), 1e-3, lambda *args: (None, time.perf_counter()))
mark("track")
run_local(robot, x, x, p, kernel, 0)
mark("run")
solver.solve_checked(robot, p[0].copy(), p[1:] - p[0], x, ProblemSettings(tolerance=1e-3), settings, 0)
mark("checked")
PopulationSolver("sde")._warm_up(robot)
mark("sde")
"""


def _run(cache: str) -> dict[str, tuple[float, float]]:
    env = dict(os.environ, XDG_CACHE_HOME=cache, PYTHONPATH=str(Path(__file__).resolve().parents[1]))
    env.pop("NUMBA_CACHE_DIR", None)
    out = subprocess.run([sys.executable, "-c", _CHILD], env=env, capture_output=True, text=True, check=True).stdout
    return {label: (float(wall), float(cpu)) for label, wall, cpu in (line.split() for line in out.splitlines())}


def _load() -> str:
    return ", ".join(f"{v:.1f}" for v in os.getloadavg())


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark; returns the exit status."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=1, help="cold starts to time (default 1)")
    args = parser.parse_args(argv)
    cold: list[dict] = []
    warm: list[dict] = []
    for i in range(args.repeat):
        with tempfile.TemporaryDirectory() as cache:
            print(f"# repetition {i + 1}: load {_load()} (1, 5, 15 min)", flush=True)
            cold.append(_run(cache))
            warm.append(_run(cache))
    print(f"\n{'step':<14} {'cold CPU [s]':>14} {'cold wall [s]':>14} {'cached CPU [s]':>15}   (min / median)")
    for step in ("imports+model", "fk", *STEPS):

        def figure(runs, index, step=step):
            values = [run[step][index] for run in runs]
            return f"{min(values):.1f} / {statistics.median(values):.1f}"

        print(f"{step:<14} {figure(cold, 1):>14} {figure(cold, 0):>14} {figure(warm, 1):>15}")
    total = [sum(run[s][1] for s in ("fk", *STEPS)) for run in cold]
    print(f"{'compile total':<14} {min(total):>7.1f} / {statistics.median(total):.1f} s CPU; load at the end {_load()}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
