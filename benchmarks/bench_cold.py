"""Cold IK and a fixed-base dual arm: how reliably and how fast coopik's solvers reach.

1. **Cold FK-sampled targets.** For each robot, ``--targets`` configurations uniform in the
   bounds (fixed seed) give reachable targets (their FK); every solve starts from the middle
   of the bounds. Success = every end-effector within ``--tolerance`` and x strictly inside
   the bounds, measured here with the robot's FK. Robots: the paper's youBot pair, three
   youBots (the team of ``examples/tasks/three_youbots.yaml``), four youBots (a team built in
   Python) and tiago_dual (two arms on one torso).
2. **tiago_dual's 5 cm circle.** 30 points of a 5 cm circle for the left gripper, the right
   one holding the relative vector it has at mid-limits, tracked from mid-limits.

The paper's objective (``sde``) is run beside ``hybrid`` on the circle: it stops centimetres
short on this robot (staying put scores better than reaching). It prints PASS/MISS against
the figures of the precise-solver issue; it asserts nothing.

Run:  python benchmarks/bench_cold.py [--targets 1000] [--algorithms hybrid lm]
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np

import coopik
from coopik.task import load_task

REPO = Path(__file__).resolve().parents[1]
ROBOTS = {
    "youbot pair": lambda: coopik.CooperativeRobot.youbots(),
    # the team of examples/tasks/three_youbots.yaml, composed from the single youBot model
    "three youbots": lambda: load_task(REPO / "examples" / "tasks" / "three_youbots.yaml").build_robot(),
    "four youbots": lambda: coopik.CooperativeRobot.team(
        [{"model": "youbot", "prefix": f"mm{k}_", "pose": [0.0, 0.5 * (k - 1), 0.0]} for k in range(1, 5)],
        [f"mm{k}_tool" for k in range(1, 5)],
    ),
    "tiago_dual": lambda: coopik.CooperativeRobot.from_example_robot_data(
        "tiago_dual", ["arm_left_tool_link", "arm_right_tool_link"]
    ),
}
# the bar per robot: the share of cold targets to reach, and the median time [s] (None: not set)
GOALS = {
    "youbot pair": (1.0, 1e-4),
    "three youbots": (1.0, None),
    "four youbots": (1.0, None),
    "tiago_dual": (0.999, None),
}


def verdict(ok: bool) -> str:
    return "PASS" if ok else "MISS"


def cold(robot, algorithm: str, n: int, tolerance: float, seed: int) -> dict:
    """Solve n cold FK-sampled targets from the middle of the bounds; success and times."""
    X = robot.sample(n, np.random.default_rng(seed))
    P = robot.positions(X)
    lower, upper = robot.bounds
    objective = coopik.ProblemSettings(tolerance=tolerance)
    middle = robot.middle  # computed once: the timed calls measure the solve, not this property
    coopik.solve_ik(
        robot, P[0, 0], P[0, 1:] - P[0, 0], middle, algorithm, objective=objective, collision=False
    )  # warm-up
    times, ok, phases = np.empty(n), np.zeros(n, dtype=bool), {}
    for i in range(n):
        start = time.perf_counter()
        sol = coopik.solve_ik(
            robot, P[i, 0], P[i, 1:] - P[i, 0], middle, algorithm, rng=i, objective=objective, collision=False
        )
        times[i] = time.perf_counter() - start
        errors = np.linalg.norm(robot.positions(sol.x)[0] - P[i], axis=1)
        ok[i] = errors.max() <= tolerance and bool(np.all((sol.x > lower) & (sol.x < upper)))
        phases[sol.phase] = phases.get(sol.phase, 0) + 1
    return {
        "share": ok.mean(),
        "found": int(ok.sum()),
        "median": float(np.median(times)),
        "p95": float(np.percentile(times, 95)),
        "max": float(times.max()),
        "phases": phases,
    }


def tiago_circle(algorithm: str, tolerance: float | None) -> dict:
    robot = ROBOTS["tiago_dual"]()
    x0 = robot.middle
    p = robot.positions(x0)[0]
    path = coopik.paths.circular(30, center=(p[0, 0] - 0.05, p[0, 1]), radius=0.05, z=p[0, 2])
    res = coopik.track_path(
        robot,
        path,
        p[1:] - p[0],
        x0,
        algorithm,
        progress=False,
        objective=coopik.ProblemSettings(tolerance=tolerance),
        collision=False,  # the plain IK's figures, as before collision avoidance was on by default
    )
    return {
        "within": int((res.errors.max(axis=1) <= 1e-6).sum()),
        "max_error": float(res.errors.max()),
        "found": int(res.found.sum()),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--targets", type=int, default=1000, help="cold targets per robot (default 1000)")
    parser.add_argument("--algorithms", nargs="+", default=["hybrid"], help="solvers to run (default hybrid)")
    parser.add_argument("--tolerance", type=float, default=1e-6, help="success threshold [m] (default 1e-6)")
    parser.add_argument("--seed", type=int, default=7, help="seed of the sampled configurations")
    args = parser.parse_args()
    print(f"load average at start: {os.getloadavg()}")
    print(
        f"\n## Cold FK-sampled targets from mid-limits, {args.targets} per robot, within {args.tolerance:g} m strictly inside\n"
    )
    print("| robot | solver | D | reached | median [ms] | p95 [ms] | max [ms] | phases | goal |")
    print("|---|---|--:|--:|--:|--:|--:|---|---|")
    for name, build in ROBOTS.items():
        robot = build()
        for algorithm in args.algorithms:
            r = cold(robot, algorithm, args.targets, args.tolerance, args.seed)
            share, median_goal = GOALS[name]
            ok = r["share"] >= share and (median_goal is None or r["median"] <= median_goal)
            goal = f">= {share:.1%}" + (f", median <= {median_goal * 1e3:g} ms" if median_goal else "")
            phases = ", ".join(f"{k} {v}" for k, v in sorted(r["phases"].items()))
            print(
                f"| {name} | {algorithm} | {robot.dof} | {r['found']}/{args.targets} | {r['median'] * 1e3:.3f} | "
                f"{r['p95'] * 1e3:.3f} | {r['max'] * 1e3:.1f} | {phases} | {goal}: {verdict(ok)} |"
            )
    print("\n## tiago_dual: a 5 cm circle of 30 points, the relative vector at mid-limits, from mid-limits\n")
    print("| solver | within 1e-6 m | found at its tolerance | max error [m] |")
    print("|---|--:|--:|--:|")
    for algorithm, tolerance in (("hybrid", 1e-9), ("sde", None)):
        r = tiago_circle(algorithm, tolerance)
        mark = f" ({verdict(r['within'] == 30)}: 30 of 30)" if algorithm == "hybrid" else ""
        print(f"| {algorithm} | {r['within']}/30{mark} | {r['found']}/30 | {r['max_error']:.2e} |")
    print(f"\nload average at end: {os.getloadavg()}")


if __name__ == "__main__":
    main()
