"""Forward-kinematics speed of the two backends on the paper's 16-DOF pair of youBots.

Prints microseconds per configuration (medians over repeats, after a warm-up so numba's
compilation or cache load is excluded) for:

- the compiled kernel through the public API, ``robot.positions(X)`` (includes the Python
  call, input checks and the output allocation);
- Pinocchio per configuration, as the reference backend ``PinocchioFK.positions`` does it
  (``to_q`` + ``framesForwardKinematics`` + copying the frame positions, one row at a time),
  and the bare ``framesForwardKinematics`` loop on configurations converted beforehand
  (Pinocchio's own cost, the fairest figure for it);

at batch sizes 30 (one generation of the paper's N = 30) and 3,000, with the ratios.
It also prints the in-kernel cost: a batch of 30 evaluated many times inside one compiled
call (FK only, and the whole objective ``coopik.problem.paper_objective.evaluate_population``), so that the
Python call overhead of ``robot.positions`` can be read off against the kernel cost.

Run:  python benchmarks/bench_fk.py [--repeats 15] [--seconds 0.2]

This is a script, not a test; the project's speed targets are printed as PASS/MISS lines.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np
import pinocchio as pin
from numba import njit
from timing import machine_lines, median_us

import coopik
from coopik.model.kinematics import PinocchioFK
from coopik.model.kinematics.compiled import fk_positions
from coopik.problem.paper_objective import CooperativeIKProblem, evaluate_population

RATIO_TARGET = 3.0  # compiled at least this many times faster than Pinocchio at batch 30
US_TARGET = 0.7  # compiled under this many microseconds per configuration


@njit(cache=False, nogil=True)
def _fk_repeat(X, repeats, arrays):
    """``fk_positions`` on the batch X, ``repeats`` times, inside one compiled call; a checksum."""
    acc = 0.0
    for _ in range(repeats):
        acc += fk_positions(X, *arrays)[0, 0, 0]
    return acc


@njit(cache=False, nogil=True)
def _objective_repeat(X, repeats, prob, f, e):
    """``evaluate_population`` on the batch X, ``repeats`` times, inside one compiled call."""
    acc = 0.0
    for _ in range(repeats):
        evaluate_population(X, prob, f, e)
        acc += f[0]
    return acc


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--repeats", type=int, default=15, help="timed repeats per measurement (median reported)")
    ap.add_argument("--seconds", type=float, default=0.2, help="approximate duration of one repeat [s]")
    ap.add_argument("--batches", type=int, nargs="+", default=[30, 3000], help="batch sizes")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)

    wall0 = time.perf_counter()
    print("bench_fk: forward kinematics of the cooperative youBot pair (D = 16, 2 end-effectors)")
    import numba

    for line in machine_lines(f"numba {numba.__version__}   pinocchio {pin.__version__}   coopik {coopik.__version__}"):
        print(line)

    robot = coopik.CooperativeRobot.youbots()
    if robot.backend != "compiled":
        print(f"the robot's backend is '{robot.backend}', not 'compiled'; nothing to compare")
        return 1
    ref = PinocchioFK(robot.model, robot.frame_ids, robot.to_q)
    model, data = robot.model, robot.model.createData()
    rng = np.random.default_rng(args.seed)

    # The two backends must agree before their speeds mean anything.
    Xc = robot.sample(500, rng)
    dev = float(np.abs(robot.positions(Xc) - ref.positions(Xc)).max())
    print(f"agreement  : max |compiled - pinocchio| = {dev:.2e} m over 500 random configurations")
    print(f"timing     : median of {args.repeats} repeats of ~{args.seconds:.2f} s each, after a warm-up call")
    print()

    rows = []
    arrays = tuple(robot.tree.arrays())  # a plain tuple: numba star-unpacks it, not a named tuple
    for n in args.batches:
        X = robot.sample(n, rng)
        Q = [robot.to_q(x) for x in X]

        def bare_pinocchio(Q=Q):
            for q in Q:
                pin.framesForwardKinematics(model, data, q)

        compiled = median_us(lambda X=X: robot.positions(X), n, args.repeats, args.seconds)
        pin_backend = median_us(lambda X=X: ref.positions(X), n, args.repeats, args.seconds)
        pin_bare = median_us(bare_pinocchio, n, args.repeats, args.seconds)
        rows.append((n, compiled, pin_backend, pin_bare))

    w = 12
    print("µs per configuration (median [min, max] over repeats)")
    head = f"{'batch':>6}  {'compiled':>{w}}  {'pinocchio':>{w}}  {'pin. bare':>{w}}  {'ratio':>7}  {'ratio bare':>10}"
    print(head)
    print("-" * len(head))
    for n, c, pb, pr in rows:
        print(f"{n:>6}  {c[0]:>{w}.3f}  {pb[0]:>{w}.3f}  {pr[0]:>{w}.3f}  {pb[0] / c[0]:>6.1f}x  {pr[0] / c[0]:>9.1f}x")
        print(
            f"{'':>6}  {f'[{c[1]:.3f}, {c[2]:.3f}]':>{w}}  {f'[{pb[1]:.2f}, {pb[2]:.2f}]':>{w}}  {f'[{pr[1]:.2f}, {pr[2]:.2f}]':>{w}}"
        )
    print("compiled   = robot.positions(X), the numba kernel through the public API (one call per batch)")
    print("pinocchio  = PinocchioFK.positions(X): to_q + framesForwardKinematics + copy, per row")
    print("pin. bare  = framesForwardKinematics only, q converted beforehand (Pinocchio's own cost)")
    print("ratio      = pinocchio / compiled; ratio bare = pin. bare / compiled")
    print()

    # In-kernel cost: one compiled call evaluates a batch of 30 many times.
    X30 = robot.sample(30, rng)
    inner = 2000
    fk_kernel = median_us(lambda: _fk_repeat(X30, inner, arrays), 30 * inner, args.repeats, args.seconds)
    problem = CooperativeIKProblem(robot, [0.6, 0.0, 0.35], [[0.0, -0.5, 0.0]], robot.middle)
    f, e = np.empty(30), np.empty((30, robot.n_ee))
    obj_kernel = median_us(
        lambda: _objective_repeat(X30, inner, problem.kernel, f, e), 30 * inner, args.repeats, args.seconds
    )
    c30 = next((c for n, c, _, _ in rows if n == 30), None)
    print(f"in-kernel cost per configuration (a batch of 30, {inner} times inside one compiled call)")
    head = f"{'what':<44}  {'µs/config':>10}"
    print(head)
    print("-" * len(head))
    print(f"{'FK only (fk_positions, incl. its output)':<44}  {fk_kernel[0]:>10.3f}")
    print(f"{'objective f-prime (evaluate_population)':<44}  {obj_kernel[0]:>10.3f}")
    if c30 is not None:
        overhead = (c30[0] - fk_kernel[0]) * 30
        print(f"{'robot.positions at batch 30 (for reference)':<44}  {c30[0]:>10.3f}")
        print(
            f"=> Python call overhead of robot.positions: {overhead:.2f} µs per call "
            f"({overhead / 30:.3f} µs per configuration at batch 30)"
        )
    print()

    print("targets")
    for n, c, pb, pr in rows:
        for label, ratio in (("PinocchioFK", pb[0] / c[0]), ("bare Pinocchio", pr[0] / c[0])):
            verdict = "PASS" if ratio >= RATIO_TARGET else "MISS"
            print(f"  batch {n:>5}: compiled >= {RATIO_TARGET:.0f}x faster than {label:<15} {ratio:6.1f}x  {verdict}")
        verdict = "PASS" if c[0] < US_TARGET else "MISS"
        print(f"  batch {n:>5}: compiled under {US_TARGET} µs per configuration     {c[0]:8.3f}  {verdict}")
    verdict = "PASS" if fk_kernel[0] < US_TARGET else "MISS"
    print(f"  in-kernel, batch 30 (no Python call): under {US_TARGET} µs      {fk_kernel[0]:8.3f}  {verdict}")
    print()
    load = ", ".join(f"{v:.2f}" for v in os.getloadavg())
    print(f"load avg at end: {load}; wall time {time.perf_counter() - wall0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
