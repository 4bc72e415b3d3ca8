"""Throughput of coopik.solve_many on cold FK-sampled targets of the youBot pair, per core count.

10,000 configurations uniform in the bounds (fixed seed) give reachable targets; each is solved
from the middle of the bounds with ``hybrid`` (``--algorithm``) at tolerance 1e-6 m. Printed per
thread count: success (within 1e-6 m, strictly inside the bounds, measured here with the FK),
wall time, targets per second per core, and the speed-up over one thread. A warm-up batch comes
first, so numba compilation is not timed. It asserts nothing.

Run:  python benchmarks/bench_batch.py [--targets 10000] [--workers 1 2]
"""

from __future__ import annotations

import argparse
import os

import numpy as np

import coopik


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--targets", type=int, default=10_000)
    parser.add_argument("--workers", type=int, nargs="+", default=[1, os.cpu_count() or 1])
    parser.add_argument("--algorithm", default="hybrid")
    parser.add_argument("--repeats", type=int, default=3, help="batches per thread count; the fastest counts")
    args = parser.parse_args()
    robot = coopik.CooperativeRobot.youbots()
    X = robot.sample(args.targets, np.random.default_rng(11))
    P = robot.positions(X)
    targets, relative = P[:, 0], P[:, 1:] - P[:, :1]
    objective = coopik.ProblemSettings(tolerance=1e-6)
    lower, upper = robot.bounds
    coopik.solve_many(robot, targets[:50], relative[:50], robot.middle, args.algorithm, objective=objective)
    print(
        f"load average at start: {os.getloadavg()}; {args.targets} cold targets, {args.algorithm}, tolerance 1e-6 m\n"
    )
    print("| threads | reached | wall [s] | targets / s / core | speed-up |")
    print("|--:|--:|--:|--:|--:|")
    base = None
    for w in args.workers:
        runs = [
            coopik.solve_many(robot, targets, relative, robot.middle, args.algorithm, objective=objective, workers=w)
            for _ in range(args.repeats)
        ]
        res = min(runs, key=lambda r: r.time)
        ok = (res.errors.max(axis=1) <= 1e-6) & np.all((res.x > lower) & (res.x < upper), axis=1)
        base = base or res.time
        print(
            f"| {res.workers} | {100 * ok.mean():.2f} % | {res.time:.3f} | {res.throughput:,.0f} | {base / res.time:.2f}x |"
        )
    print(f"\nload average at end: {os.getloadavg()}")


if __name__ == "__main__":
    main()
