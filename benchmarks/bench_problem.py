"""What one warm solve costs through a bound ``coopik.Problem`` and through ``coopik.solve_ik``.

On the paper's youBot pair with ``hybrid``: the points of the paper's circle (200), each solved
from the answer to the point before (a warm start, as a controller calling the solver in a loop
does). Three problems:

- positions only (collision off);
- positions and both approach axes held facing each other, horizontal (collision off);
- positions and collision avoidance (clearance 0.02 m, the default where the model has geometry).

Per problem: the median wall time per call over ``--repeats`` passes of the whole path, for
``problem.solve`` (bound once by ``coopik.bind``) and for ``coopik.solve_ik`` (everything resolved
on every call), their ratio, and how many answers were found. Printed against issue 18's
targets: ``problem.solve`` at most 0.03 ms with the axis goals and 0.05 ms with collision
avoidance, and ``solve_ik`` at most 1.5× ``problem.solve``.

Run:  python benchmarks/bench_problem.py [--repeats 5]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from timing import machine_lines

import coopik
from coopik import paper
from coopik.goals import Orientation

FACING = [Orientation(axis="z", direction=(0.0, -1.0, 0.0)), Orientation(axis="z", direction=(0.0, 1.0, 0.0))]
PROBLEMS = {  # name: (goal options, the target [ms] for problem.solve or None)
    "positions": ({"collision": False}, None),
    "two axis goals": ({"collision": False, "orientation": FACING}, 0.03),
    "collision": ({}, 0.05),
}


def _pass(solve, path, relative, x0) -> tuple[float, int]:
    """One warm pass along ``path``: (median seconds per call, answers found)."""
    x, times, found = x0, [], 0
    for target in path:
        start = time.perf_counter()
        sol = solve(target, relative, x)
        times.append(time.perf_counter() - start)
        found += bool(sol.found)
        x = sol.x
    return float(np.median(times)), found


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="passes of the path per solver (default 5)")
    args = parser.parse_args()
    for line in machine_lines(f"coopik {coopik.__version__}"):
        print(line)
    robot = coopik.CooperativeRobot.youbots()
    path, relative = coopik.paths.circular(200), paper.RELATIVE
    # the answer to the circle's first point, so that every call is warm
    x0 = coopik.solve_ik(robot, path[0], relative, paper.x0(1), collision=False).x
    print(f"{'problem':<16} {'Problem.solve':>14} {'solve_ik':>10} {'ratio':>6} {'found':>9}  target")
    for name, (options, target) in PROBLEMS.items():
        problem = coopik.bind(robot, **options)

        def direct(p, r, x, options=options):
            return coopik.solve_ik(robot, p, r, x, **options)

        medians = {}
        for label, solve in (("bound", problem.solve), ("solve_ik", direct)):
            _pass(solve, path[:5], relative, x0)  # compile or load the kernels of these goals
            runs = [_pass(solve, path, relative, x0) for _ in range(args.repeats)]
            medians[label] = (float(np.median([r[0] for r in runs])), runs[-1][1])
        bound, direct_ = medians["bound"][0] * 1e3, medians["solve_ik"][0] * 1e3
        ratio = direct_ / bound
        verdicts = []
        if target is not None:
            verdicts.append(f"{'PASS' if bound <= target else 'MISS'} bound <= {target} ms")
            verdicts.append(f"{'PASS' if ratio <= 1.5 else 'MISS'} solve_ik <= 1.5x")
        print(
            f"{name:<16} {bound:>11.4f} ms {direct_:>7.4f} ms {ratio:>6.2f} {medians['bound'][1]:>5}/{len(path)}  "
            + "; ".join(verdicts)
        )


if __name__ == "__main__":
    main()
