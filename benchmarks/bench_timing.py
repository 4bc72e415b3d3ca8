"""What timing a tracked path costs: coopik.retime on the paper's 200-point circle.

The circle is tracked once with hybrid (not timed here), then timed with TOPP-RA, with the
master's speed capped at 0.1 m/s and without a cap, ``--repeats`` times each after a warm-up
call (which pays the imports and the Jacobian kernel's compilation or cache load). Prints the
median, fastest and slowest wall time per call (and the median CPU time of the process, which
other programs on a loaded machine inflate less), the motion's duration and samples, and how
far the sampled motion comes to its limits (1.0 = at the limit).

Run:  python benchmarks/bench_timing.py [--repeats 15]

This is a script, not a test; the project's speed target is printed as a PASS/MISS line.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np
from timing import machine_lines

import coopik
from coopik import paper

TARGET = 0.1  # [s] timing the 200 points takes at most this long
CAP = 0.1  # [m/s] the master's speed cap of the capped case


def _limits_reached(robot, motion) -> str:
    """The largest sampled velocity and acceleration over their limits, and the master's speed over its cap."""
    v = np.abs(motion.qd / motion.limits.velocity).max()
    a = np.abs(motion.qdd / motion.limits.acceleration).max()
    text = f"velocity/limit {v:.5f}, acceleration/limit {a:.5f}"
    if motion.object_speed is not None:
        p = robot.positions(motion.q)[:, 0]
        speed = np.linalg.norm(np.diff(p, axis=0), axis=1) / np.diff(motion.t)
        text += f", master speed/cap {speed.max() / motion.object_speed:.5f}"
    return text


def main() -> int:
    """Track the circle, time it, print the figures."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15, help="timed calls per case (default 15)")
    args = parser.parse_args()
    from importlib.metadata import version

    print("\n".join(machine_lines(f"toppra {version('toppra')}")))
    robot = coopik.CooperativeRobot.youbots()
    result = coopik.track_path(robot, coopik.paths.circular(200), paper.RELATIVE, paper.x0(1), progress=False)
    print(f"path       : the paper's circle, {result.n_points} points tracked with {result.algorithm}")
    worst = 0.0
    for label, cap in ((f"cap {CAP:g} m/s", CAP), ("no cap", None)):
        motion = coopik.retime(result, object_speed=cap)  # warm-up
        times, cpu = [], []
        for _ in range(args.repeats):
            t0, c0 = time.perf_counter(), time.process_time()
            motion = coopik.retime(result, object_speed=cap)
            times.append(time.perf_counter() - t0)
            cpu.append(time.process_time() - c0)
        median = float(np.median(times))
        worst = max(worst, median)
        print(
            f"retime ({label:<12}): median {median * 1e3:7.2f} ms wall (min {min(times) * 1e3:.2f}, max "
            f"{max(times) * 1e3:.2f}), {np.median(cpu) * 1e3:.2f} ms CPU, over {args.repeats}; "
            f"duration {motion.duration:.3f} s, {motion.t.size} samples at {motion.rate:g} Hz"
        )
        print(f"    sampled: {_limits_reached(robot, motion)}")
    verdict = "PASS" if worst <= TARGET else "MISS"
    print(
        f"{verdict}: timing the {result.n_points} points takes {worst * 1e3:.1f} ms (target <= {TARGET * 1e3:.0f} ms)"
    )
    print(f"load avg   : {', '.join(f'{v:.2f}' for v in os.getloadavg())} (1, 5, 15 min) at the end")
    return 0


if __name__ == "__main__":
    sys.exit(main())
