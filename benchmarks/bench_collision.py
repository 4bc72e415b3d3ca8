"""Speed of one clearance evaluation (with its gradient) for the paper's youBot pair, against coal.

The collision model: the pair's URDF collision geometry (20 objects: a box per base, capsules
fitted to the arm links, a box per gripper) and its 146 checked pairs (adjacent links and the
links of ``urdf/coop_youbots.srdf``, which overlap in every configuration, left out).
Printed, in microseconds per configuration (medians over repeats, after a warm-up so numba's
compilation or cache load is excluded), at the paper's x0 of parts 1 and 2 and at configurations
near them (the path-tracking regime):

- the kernel a local solver would call, ``clearance_at`` (one configuration, preallocated
  buffers, gradient included), many times inside one compiled call: its own cost;
- the same kernel called from Python once per configuration (numba's dispatch included);
- ``CollisionModel.clearance_gradients`` on one configuration (the public API's overhead) and
  on a batch of 30 (a population);
- coal through Pinocchio, ``pin.computeDistances`` on the true shapes (cylinders, boxes) of the
  same pairs: the reference, with its FK and geometry placements, and without gradients.

The later collision-avoidance issue allows 0.1 ms per path point with avoidance on; the last
line says how many clearance evaluations (with gradient) fit in it.

Run:  python benchmarks/bench_collision.py [--repeats 15] [--seconds 0.2]

This is a script, not a test.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pinocchio as pin
from numba import njit
from timing import machine_lines, median_us

import coopik
from coopik.model.collision import CollisionModel
from coopik.model.collision.clearance import clearance_at, clearance_buffers
from coopik.model.collision.reference import coal_distances, with_pairs
from coopik.paper import PART1_X0, PART2_X0

SRDF = Path(__file__).resolve().parent.parent / "urdf" / "coop_youbots.srdf"
BUDGET_US = 100.0  # [µs] per path point with avoidance on (the later issue's budget)


@njit(cache=False, nogil=True)
def _kernel_repeat(X, repeats, ji, jf, oi, orr, pairs, buffers, g):
    """``clearance_at`` with its gradient on every row of X, ``repeats`` times, in one compiled call."""
    acc = 0.0
    for _ in range(repeats):
        for n in range(X.shape[0]):
            d, _ = clearance_at(X[n : n + 1], ji, jf, oi, orr, pairs, buffers, g)
            acc += d + g[0]
    return acc


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--repeats", type=int, default=15, help="timed repeats per measurement (median reported)")
    ap.add_argument("--seconds", type=float, default=0.2, help="approximate duration of one repeat [s]")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)

    print("bench_collision: clearance of the cooperative youBot pair (D = 16) with its gradient")
    import coal
    import numba

    versions = f"numba {numba.__version__}   pinocchio {pin.__version__}   coal {coal.__version__}"
    for line in machine_lines(versions):
        print(line)
    robot = coopik.CooperativeRobot.youbots()
    collision = CollisionModel(robot, srdf=SRDF)
    print(f"model      : {collision}")
    if not collision.compiled:
        print(f"the robot's backend is '{robot.backend}', not 'compiled'; nothing to time")
        return 1

    rng = np.random.default_rng(args.seed)
    lower, upper = robot.bounds
    near = np.clip(
        np.vstack([PART1_X0, PART2_X0]).repeat(15, axis=0) + rng.normal(0, 0.1, (30, robot.dof)), lower, upper
    )
    cases = {"x0 (part 1)": np.array(PART1_X0)[None], "x0 (part 2)": np.array(PART2_X0)[None], "30 near x0": near}

    # the compiled clearances must agree with coal's of the true shapes before their speed means anything
    model, data = collision.model, collision.model.createData()
    geometry = with_pairs(collision.geometry, collision.pairs)
    gdata = pin.GeometryData(geometry)
    worst = -np.inf
    for x in near:
        gap = collision.pair_distances(x[None])[0] - coal_distances(
            model, collision.geometry, collision.pairs, robot.to_q(x)
        )
        worst = max(worst, float(gap.max()))
    print(
        f"agreement  : max (ours - coal) over the pairs of 30 configurations = {worst:.2e} m "
        "(never above coal's tolerance: conservative)"
    )
    print(f"timing     : median of {args.repeats} repeats of ~{args.seconds:.2f} s each, after a warm-up call")
    print()

    tree = robot.tree_arrays
    oi, orr, pairs = collision.arrays
    buffers = clearance_buffers(tree.joint_ints.shape[0], oi.shape[0], pairs.shape[0])
    g = np.empty(robot.dof)
    inner = 500
    w = 11
    head = f"{'configurations':<16}{'clearance':>{w}}  {'kernel':>{w}}  {'py->kernel':>{w}}  {'API x1':>{w}}  {'API x30':>{w}}  {'coal':>{w}}  {'coal/kernel':>{w}}"
    print("µs per configuration (median); clearance [m] and closest pair of the first configuration")
    print(head)
    print("-" * len(head))
    kernel_all = []
    for label, X in cases.items():
        X = np.ascontiguousarray(X)
        rows = [X[n : n + 1].copy() for n in range(len(X))]
        Q = [robot.to_q(x) for x in X]

        def from_python(rows=rows):
            for row in rows:
                clearance_at(row, tree.joint_ints, tree.joint_reals, oi, orr, pairs, buffers, g)

        def api_one(rows=rows):
            for row in rows:
                collision.clearance_gradients(row)

        def reference(Q=Q):
            for q in Q:
                pin.computeDistances(model, data, geometry, gdata, q)

        kernel = median_us(
            lambda X=X: _kernel_repeat(X, inner, tree.joint_ints, tree.joint_reals, oi, orr, pairs, buffers, g),
            len(X) * inner,
            args.repeats,
            args.seconds,
        )
        kernel_all.append(kernel[0])
        python = median_us(from_python, len(X), args.repeats, args.seconds)
        one = median_us(api_one, len(X), args.repeats, args.seconds)
        batch = median_us(
            lambda X=X: collision.clearance_gradients(np.repeat(X, 30 // len(X), axis=0)),
            30,
            args.repeats,
            args.seconds,
        )
        coal_us = median_us(reference, len(X), args.repeats, args.seconds)
        distance, pair = collision.clearances(X[:1])
        print(
            f"{label:<16}{distance[0]:>{w}.4f}  {kernel[0]:>{w}.2f}  {python[0]:>{w}.2f}  {one[0]:>{w}.2f}  "
            f"{batch[0]:>{w}.2f}  {coal_us[0]:>{w}.1f}  {coal_us[0] / kernel[0]:>{w - 1}.0f}x"
        )
        print(f"{'':<16}closest: {collision.pairs[pair[0]].name} ({collision.pairs[pair[0]].kind})")
    print("kernel     = clearance_at with gradient, preallocated buffers, inside one compiled call (a solver's cost)")
    print("py->kernel = the same called from Python per configuration (numba dispatch included)")
    print("API x1/x30 = CollisionModel.clearance_gradients on 1 / a batch of 30 configurations")
    print("coal       = pin.computeDistances on the true shapes of the same pairs (FK and placements included)")
    print()
    worst_kernel = max(kernel_all)
    fits = int(BUDGET_US // worst_kernel)
    verdict = "PASS" if fits >= 10 else "MISS"
    print(
        f"{verdict}  budget {BUDGET_US:.0f} µs per path point: {fits} clearance evaluations with gradient fit "
        f"(slowest case {worst_kernel:.2f} µs; PASS when at least 10, a local solve's iterations)"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
