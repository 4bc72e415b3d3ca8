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
from pathlib import Path

import coopik
from coopik import paper, viz

__all__ = ["tracked_run", "main"]


def tracked_run(robot: coopik.CooperativeRobot, m: int) -> coopik.TrackingResult:
    """The paper's circular path from its part-1 x0, tracked by the default solver (hybrid)."""
    return coopik.track_path(
        robot, coopik.paths.circular(m), paper.RELATIVE, paper.x0(1), rng=1, progress=False, collision=False
    )


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=200, help="path points (animation frames)")
    parser.add_argument("--repeats", type=int, default=5, help="exports to take the median of")
    parser.add_argument("--keep", type=Path, default=None, help="also write the page here")
    args = parser.parse_args(argv)

    robot = coopik.CooperativeRobot.youbots()
    run = tracked_run(robot, args.points)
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
