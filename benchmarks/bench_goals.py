"""What goals cost: ``hybrid`` on the paper's four paths with and without orientation targets and collision avoidance.

Per path (the paper's youBot pair, 200 points, x0 of part 1) ``coopik.track_path`` runs in
four set-ups:

* **plain**: the paper's task (relative vector 0.5 m), positions only;
* **collision**: the same task with collision avoidance on (clearance 0.02 m, every pair of
  the pair's 20 collision objects that is not adjacent or disabled);
* **facing**: both approach axes held horizontal and facing each other, positions too;
* **short + collision**: the relative vector shortened to 0.25 m, where the bases would
  overlap at every point, with collision avoidance on.

Time per point: the wall time of one ``track_path`` call over the path divided by its points
(the median of ``--repeats`` calls, after one warm-up call that compiles or loads every kernel).
Also printed: points found (within 1e-6 m, and the goals held), the largest error and the least
clearance. TRAC-IK and Pink have no collision avoidance or axis goals, so they are not in this
run (their position-only figures are in ``bench_peers.py``).

    python benchmarks/bench_goals.py [--points 200] [--repeats 3]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from timing import machine_lines

import coopik
from coopik import paper
from coopik.goals import Orientation

BUDGET = 0.1e-3  # [s] the budget per point with collision avoidance
FACING = paper.RELATIVE[0] / np.linalg.norm(paper.RELATIVE[0])
SETUPS = {
    "plain": (paper.RELATIVE, {"collision": False}),
    "collision": (paper.RELATIVE, {"collision": {"clearance": 0.02}}),
    "facing": (
        paper.RELATIVE,
        {
            "orientation": [Orientation(direction=tuple(FACING)), Orientation(direction=tuple(-FACING))],
            "collision": False,
        },
    ),
    "short + collision": (0.5 * paper.RELATIVE, {"collision": {"clearance": 0.02}}),
}


def run(robot, path, relative, options) -> tuple[float, coopik.TrackingResult]:
    t0 = time.perf_counter()
    result = coopik.track_path(robot, path, relative, paper.x0(1), "hybrid", rng=0, progress=False, **options)
    return (time.perf_counter() - t0) / len(path), result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=200)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    for line in machine_lines(f"coopik {coopik.__version__}"):
        print(line)
    robot = coopik.CooperativeRobot.youbots()
    print(f"\nhybrid, youBot pair, {args.points} points per path; ms per point = track_path wall / points\n")
    print(f"{'path':<12} {'set-up':<18} {'ms/point':>9} {'found':>8} {'max err [m]':>12} {'min clear [m]':>14}")
    medians: dict[str, list[float]] = {name: [] for name in SETUPS}
    for name in paper.PATHS:
        path = coopik.paths.get(name)(args.points)
        for setup, (relative, options) in SETUPS.items():
            run(robot, path, relative, options)  # warm-up: kernels compiled or loaded, models built
            walls, result = [], None
            for _ in range(args.repeats):
                wall, result = run(robot, path, relative, options)
                walls.append(wall)
            wall = float(np.median(walls))
            medians[setup].append(wall)
            clearance = "-" if result.clearance is None else f"{result.clearance.min():.5f}"
            print(
                f"{name:<12} {setup:<18} {wall * 1e3:9.4f} {int(result.found.sum()):>4}/{len(path):<3}"
                f" {result.errors.max():12.1e} {clearance:>14}"
            )
    print()
    plain = np.median(medians["plain"])
    for setup in SETUPS:
        value = np.median(medians[setup])
        print(f"median over the paths, {setup:<18}: {value * 1e3:.4f} ms per point ({value / plain:.1f}x plain)")
    worst = max(max(medians["collision"]), max(medians["short + collision"]))
    verdict = "PASS" if worst <= BUDGET else "FAIL"
    print(
        f"{verdict} with collision avoidance every path takes <= {BUDGET * 1e3:.1f} ms per point (worst {worst * 1e3:.4f})"
    )


if __name__ == "__main__":
    main()
