"""What path-level planning costs: ``track_path`` with the ``multistart`` planner against the greedy tracker.

Two parts, on the paper's youBot pair with ``hybrid``:

1. **The paper's four paths** (200 points, x0 of part 1, positions only), where no jump
   threatens: the planner only judges continuity, so it should cost little. Per path, the median
   over ``--repeats`` calls of the wall time per point, both planners, and their ratio; PASS when
   every ratio is at most 2 (the issue's bound).
2. **The bar carried around the circle** (``examples/tasks/carry_bar_circle.yaml``: both
   approach axes along the bar, which turns once; the paper's bounds): greedy tracking jumps
   where a base heading meets its bound, the planner solves the first point again from other
   starts. Printed: points found, jumps, the largest step after the first point, and the time.

Each set-up runs once untimed first (numba compiles or loads its kernels).

    python benchmarks/bench_planner.py [--points 200] [--repeats 5]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
from timing import machine_lines

import coopik
from coopik import paper
from coopik.task import load_task

RATIO = 2.0  # the bound on the planner's cost where no jump threatens
CARRY = Path(__file__).resolve().parents[1] / "examples" / "tasks" / "carry_bar_circle.yaml"


def per_point(run, points: int, repeats: int) -> tuple[float, object]:
    run()  # compile or load the kernels
    times, result = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = run()
        times.append((time.perf_counter() - t0) / points)
    return float(np.median(times)), result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=200)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    for line in machine_lines(f"coopik {coopik.__version__}"):
        print(line)
    robot = coopik.CooperativeRobot.youbots()
    print(f"\n1. paper paths, {args.points} points, hybrid, positions only: ms per point (median of {args.repeats})")
    print(f"{'path':<12} {'greedy':>8} {'planned':>8} {'ratio':>6} {'found':>8} {'jumps':>6}")
    ratios = []
    for name in paper.PATHS:
        path = coopik.paths.get(name)(args.points)

        def track(planner, path=path):
            return coopik.track_path(robot, path, paper.RELATIVE, paper.x0(1), progress=False, planner=planner)

        greedy, _ = per_point(lambda: track("greedy"), args.points, args.repeats)
        planned, result = per_point(lambda: track("multistart"), args.points, args.repeats)
        ratios.append(planned / greedy)
        print(
            f"{name:<12} {greedy * 1e3:>8.4f} {planned * 1e3:>8.4f} {planned / greedy:>6.2f} "
            f"{int(result.found.sum()):>4}/{args.points} {len(result.jumps):>6}"
        )
    worst = max(ratios)
    print(
        f"{'PASS' if worst <= RATIO else 'MISS'} planner / greedy at most {RATIO:g} on every path (worst {worst:.2f})"
    )

    task = load_task(CARRY)
    poses, grasps = task.object_poses(), np.array(task.task.object.grasps)
    x0, options = task.initial_x(robot), task.goal_options(robot)
    print(f"\n2. {CARRY.name}: the bar turns once around the circle ({poses.positions.shape[0]} points)")
    for planner in ("greedy", "multistart"):
        options["planner"] = planner
        seconds, result = per_point(
            lambda: coopik.track_object(robot, poses, grasps, x0, progress=False, **options), 1, args.repeats
        )
        step = float(np.abs(np.diff(result.x, axis=0)).max())
        jumps = ", ".join(f"{j['point']} {j['joint']} {j['step']:.2f}" for j in result.jumps) or "none"
        print(
            f"{planner:<11} found {int(result.found.sum())}/{len(result.found)}, largest step after the first "
            f"point {step:.4f}, {seconds * 1e3:.1f} ms for the path; jumps: {jumps}"
        )


if __name__ == "__main__":
    main()
