"""Export time and file size of the HTML animation of a 200-point run of the youBot pair.

Run: ``python benchmarks/bench_viz.py [--points 200] [--repeats 5] [--keep animation.html]``.
Prints the median export time (robot loading excluded, each export builds its scene afresh)
and the size of the file written.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
import types
from pathlib import Path

import numpy as np

import coopik
from coopik import viz

__all__ = ["smooth_run", "main"]


def smooth_run(robot: coopik.CooperativeRobot, m: int) -> types.SimpleNamespace:
    """A stand-in tracking result: the youBots face each other and sway, bases and arms alike."""
    t = np.linspace(0.0, 2.0 * np.pi, m)[:, None]
    arm = np.array([0.0, 1.1, -1.0, 1.6, 0.0])
    sway = np.array([0.5, 0.35, -0.35, 0.3, 0.8])
    x = np.zeros((m, robot.dof))
    x[:, 0:3] = np.hstack([-0.7 + 0.2 * np.sin(t), 0.15 * np.sin(2 * t), 0.2 * np.sin(t)])
    x[:, 3:8] = arm + np.sin(t) * sway
    x[:, 8:11] = np.hstack([0.7 + 0.2 * np.sin(t), 0.15 * np.sin(2 * t), np.pi - 0.01 - 0.2 * np.sin(t)])
    x[:, 11:16] = arm - np.sin(t) * sway
    x = np.clip(x, robot.lower, robot.upper)
    positions = robot.positions(x)
    targets = positions + 0.03 * np.concatenate([np.sin(3 * t), np.cos(3 * t), 0 * t], axis=1)[:, None, :]
    return types.SimpleNamespace(
        x=x, targets=targets, positions=positions, end_effectors=list(robot.end_effectors), robot=lambda: robot
    )


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=200, help="path points (animation frames)")
    parser.add_argument("--repeats", type=int, default=5, help="exports to take the median of")
    parser.add_argument("--keep", type=Path, default=None, help="also write the page here")
    args = parser.parse_args(argv)

    robot = coopik.CooperativeRobot.youbots()
    run = smooth_run(robot, args.points)
    viz.export_html(run, Path(tempfile.gettempdir()) / "coopik-bench-warmup.html")  # imports, caches

    times = []
    with tempfile.TemporaryDirectory() as folder:
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            out = viz.export_html(run, Path(folder) / "animation.html")
            times.append(time.perf_counter() - t0)
        size = out.stat().st_size
        if args.keep is not None:
            args.keep.write_bytes(out.read_bytes())

    print(f"youBot pair, {args.points} points, {args.repeats} exports")
    print(f"export time: median {statistics.median(times):.3f} s (min {min(times):.3f}, max {max(times):.3f})")
    print(f"file size:   {size / 1e6:.2f} MB ({size} bytes)")


if __name__ == "__main__":
    main()
