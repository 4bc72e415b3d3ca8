"""IK speed and success of coopik on the paper's cooperative youBot problem (D = 16).

Three parts, printed in one run:

1. Path tracking: every algorithm in ``coopik.optimizers.names()`` tracks the first points of
   each of the four paper paths (reconstruction §5.5, M = 200 spacing) from the part-1 x0 of
   §5.4 with relative [[0, -0.5, 0]] (p2* = p1* - d, d = (0, 0.5, 0)), through
   ``track_path(..., progress=False)``. Per point: median and p95 time, mean generations,
   success rate (every e_k < 1e-4 m inside the bounds), RMS error and mean motion.
2. A plain numpy SDE written here (vectorised over the population: SAMDECO mutation eq. 22,
   binomial crossover eq. 20, greedy selection eq. 21, objective eqs. 11-18 with FK by
   batched numpy transforms of the standard DH chain of Table 1 on the planar base and bTm,
   stop rule max e_k < 1e-4 m) tracks fewer points of the same paths, so the ratio
   numpy-time / coopik-time per point can be read off. Its objective is first checked
   against coopik's compiled one.
3. Random reachable targets (like TRAC-IK's benchmark): x uniform in the bounds, target =
   FK(x)'s master position, relative = p2(x) - p1(x), solved by SDE with x_prev = the
   middle of the bounds. Success rate at 1e-4 m, median / p95 time.

``--quick`` runs a smaller version; ``--warm-start`` repeats parts 1 and 3 with
``warm_start=True`` (x_prev put into the initial population) to show its effect.

Run:  python benchmarks/bench_ik.py [--quick] [--warm-start]

Times are the solver's own wall time (``IKSolution.time``: the compiled run, from the
initial population to the stop); "wall" adds everything ``track_path`` / ``solve_ik`` do per
point in Python. Compilation is excluded (a warm-up solve per algorithm comes first).
This is a script, not a test.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time

import numpy as np

import coopik
from coopik.optimizers import make_settings, names
from coopik.problem.paper_objective import CooperativeIKProblem

PI = np.pi
X01 = [0.0, 0.0, 0.0, 0.0, PI / 2, -PI / 2, PI / 2, 0.0]  # reconstruction §5.4, part 1
X02 = [0.0, -0.5, 0.0, 0.0, PI / 2, -PI / 2, PI / 2, 0.0]
X0 = np.array(X01 + X02)
RELATIVE = np.array([[0.0, -0.5, 0.0]])  # p2* - p1* = -d, d = (0, 0.5, 0) (§5.3)
PATH_POINTS = 200  # the paper's M: the paths are sampled at this spacing, then cut


# ---- the plain numpy reference ------------------------------------------------------------

# Table 1 (standard DH, SI): rows (a, alpha, d); theta is the joint variable.
DH = np.array(
    [
        [0.033, PI / 2, 0.147],
        [0.155, 0.0, 0.0],
        [0.135, 0.0, 0.0],
        [0.0, PI / 2, 0.0],
        [0.0, 0.0, 0.2175],
    ]
)
MOUNT = np.array([0.1662, 0.0, 0.0989])  # bTm, world frame on the floor (reconstruction §2.3)


def numpy_positions(X: np.ndarray) -> np.ndarray:
    """End-effector positions (N, 2, 3) of X (N, 16) by batched numpy transforms (eqs. 3-10)."""
    Y = X.reshape(-1, 8)  # both mobile manipulators as one batch of 2N chains
    M = Y.shape[0]
    c, s = np.cos(Y[:, 2]), np.sin(Y[:, 2])
    R = np.zeros((M, 3, 3))
    R[:, 0, 0], R[:, 0, 1], R[:, 1, 0], R[:, 1, 1], R[:, 2, 2] = c, -s, s, c, 1.0  # wTb rotation
    p = np.stack([Y[:, 0], Y[:, 1], np.zeros(M)], axis=1)  # wTb translation
    p = p + R @ MOUNT  # bTm: a pure translation
    for j, (a, alpha, d) in enumerate(DH):
        th = Y[:, 3 + j]
        ct, st, ca, sa = np.cos(th), np.sin(th), np.cos(alpha), np.sin(alpha)
        t = np.stack([a * ct, a * st, np.full(M, d)], axis=1)
        A = np.empty((M, 3, 3))
        A[:, 0, 0], A[:, 0, 1], A[:, 0, 2] = ct, -st * ca, st * sa
        A[:, 1, 0], A[:, 1, 1], A[:, 1, 2] = st, ct * ca, -ct * sa
        A[:, 2, 0], A[:, 2, 1], A[:, 2, 2] = 0.0, sa, ca
        p = p + np.einsum("mij,mj->mi", R, t)
        R = R @ A
    return p.reshape(-1, 2, 3)


class NumpyObjective:
    """f'(X) of eqs. 11-18 in numpy (alpha 1.5, beta 0.6, delta 1000, Euclidean norms)."""

    def __init__(self, target, relative, x_prev, lower, upper, alpha=1.5, beta=0.6, delta=1000.0):
        self.targets = np.vstack([target, np.asarray(target) + np.asarray(relative).reshape(-1, 3)])
        self.x_prev, self.lower, self.upper = np.asarray(x_prev, float), lower, upper
        self.alpha, self.beta, self.delta = alpha, beta, delta

    def __call__(self, X):
        e = np.linalg.norm(numpy_positions(X) - self.targets, axis=2)  # (N, 2) eqs. 12-13
        motion = np.linalg.norm(X - self.x_prev, axis=1)  # eq. 14
        below = np.where(X <= self.lower, (X - self.lower) ** 2, 0.0).sum(axis=1)  # eq. 16
        above = np.where(X >= self.upper, (X - self.upper) ** 2, 0.0).sum(axis=1)  # eq. 17
        return self.alpha * e.sum(axis=1) + self.beta * motion + self.delta * (below + above), e


def numpy_sde(objective, lower, upper, rng, N=30, gmax=1000, F=0.5, CR=0.8, tol=1e-4):
    """The paper's SDE (Algorithm 1), vectorised over the population; returns (x, e, G, found)."""
    D = lower.size
    pop = lower + rng.random((N, D)) * (upper - lower)  # eq. 23
    fit, err = objective(pop)
    rows = np.arange(N)
    off_diagonal = ~np.eye(N, dtype=bool)

    def met(b):  # stop test on the best: every e_k < tol (and inside the bounds, as coopik)
        return err[b].max() < tol and np.all((pop[b] >= lower) & (pop[b] <= upper))

    g, b = 0, int(np.argmin(fit))
    while not met(b) and g < gmax:
        g += 1
        greedy = rng.random(N) < g / gmax  # eq. 22: best/2 with probability G/Gmax
        keys = np.where(off_diagonal, rng.random((N, N)), 2.0)
        r = np.argsort(keys, axis=1)[:, :4]  # r1..r4 distinct and != i
        x1, x2, x3, x4 = pop[r[:, 0]], pop[r[:, 1]], pop[r[:, 2]], pop[r[:, 3]]
        v = np.where(greedy[:, None], pop[b] + F * (x1 - x2) + F * (x3 - x4), x1 + F * (x2 - x3))
        cross = rng.random((N, D)) <= CR  # eq. 20
        cross[rows, rng.integers(0, D, N)] = True
        u = np.where(cross, v, pop)
        fu, eu = objective(u)
        keep = fu <= fit  # eq. 21
        pop[keep], fit[keep], err[keep] = u[keep], fu[keep], eu[keep]
        b = int(np.argmin(fit))
    return pop[b].copy(), err[b].copy(), g, bool(met(b))


# ---- helpers ----------------------------------------------------------------------------------


def _machine(argv) -> list[str]:
    import numba
    import pinocchio

    cpu = platform.processor() or "?"
    try:
        with open("/proc/cpuinfo") as f:
            found = [ln.split(":", 1)[1].strip() for ln in f if ln.startswith("model name")]
        cpu = found[0] if found else cpu
    except OSError:
        pass
    return [
        f"command    : {' '.join([os.path.basename(sys.executable)] + list(argv))}",
        f"cpu        : {cpu} ({os.cpu_count()} logical cores, {len(os.sched_getaffinity(0))} usable)",
        f"python     : {platform.python_version()}   numpy {np.__version__}   numba {numba.__version__}   "
        f"pinocchio {pinocchio.__version__}   coopik {coopik.__version__}",
        f"load avg   : {_load()} (1, 5, 15 min) at start",
    ]


def _load() -> str:
    return ", ".join(f"{v:.2f}" for v in os.getloadavg())


def _stats(t: np.ndarray) -> tuple[float, float, float]:
    """(median, p95, mean) of times in seconds."""
    return float(np.median(t)), float(np.percentile(t, 95)), float(np.mean(t))


def _ms(v: float) -> str:
    return f"{v * 1e3:9.2f}"


def _warm_up(robot, algorithms) -> None:
    target = robot.positions(X0)[0]
    for alg in algorithms:
        settings = make_settings(alg, max_generations=3)
        for warm in (False, True):
            coopik.solve_ik(
                robot, target[0], target[1:] - target[0], X0, alg, settings, rng=0, warm_start=warm, collision=False
            )


def _track(robot, algorithm, path, seed, warm_start):
    """Track ``path``; returns the result and the per-point wall times [s]."""
    stamps = []
    t0 = time.perf_counter()
    res = coopik.track_path(
        robot,
        path,
        RELATIVE,
        X0,
        algorithm,
        rng=seed,
        progress=False,
        collision=False,  # the paper's set-up
        warm_start=warm_start,
        on_point=lambda k, sol: stamps.append(time.perf_counter()),
    )
    wall = np.diff(np.array([t0] + stamps))
    return res, wall


# ---- the three parts --------------------------------------------------------------------------


def part_paths(robot, algorithms, points, seed, warm_start):
    """Part 1; returns {(alg, path): (result, wall)}."""
    out = {}
    for alg in algorithms:
        for name in coopik.paths.names():
            path = coopik.paths.get(name)(PATH_POINTS)[:points]
            out[alg, name] = _track(robot, alg, path, seed, warm_start)
    return out


def print_paths(runs, algorithms, points, title):
    print(title)
    head = (
        f"{'algorithm':<9} {'path':<12} {'pts':>4} {'median ms':>9} {'p95 ms':>9} {'mean ms':>9} "
        f"{'wall med':>9} {'mean G':>7} {'success':>8} {'RMS e [m]':>10} {'motion':>7}"
    )
    print(head)
    print("-" * len(head))
    for alg in algorithms:
        results = [runs[alg, n] for n in coopik.paths.names()]
        for name, (res, wall) in zip(coopik.paths.names(), results):
            _path_row(alg, name, res.time, wall, res.generations, res.found, res.errors, res.motion)

        def cat(attr, results=results):
            return np.concatenate([getattr(r, attr) for r, _ in results])

        _path_row(
            alg,
            "all 4",
            cat("time"),
            np.concatenate([w for _, w in results]),
            cat("generations"),
            cat("found"),
            cat("errors"),
            cat("motion"),
        )
        print()
    print("time = IKSolution.time (compiled solve); wall med = median wall time per point of track_path;")
    print("success = every e_k < 1e-4 m inside the bounds; RMS e = max over the two end-effectors;")
    print(f"motion = mean ||x(k) - x(k-1)||; first {points} of the {PATH_POINTS}-point paths, x0 of §5.4 part 1")
    print()


def _path_row(alg, name, t, wall, gens, found, errors, motion):
    med, p95, mean = _stats(t)
    rms = float(np.sqrt(np.mean(errors**2, axis=0)).max())
    print(
        f"{alg:<9} {name:<12} {t.size:>4} {_ms(med)} {_ms(p95)} {_ms(mean)} {_ms(float(np.median(wall)))} "
        f"{gens.mean():>7.1f} {100 * found.mean():>7.1f}% {rms:>10.2e} {motion.mean():>7.4f}"
    )


def part_numpy(robot, points, seed, sde_runs):
    """Part 2: the numpy SDE on the first ``points`` of each path; prints the comparison."""
    lower, upper = robot.bounds
    # the reference must solve the same problem: compare objectives on random populations
    Xc = robot.sample(300, np.random.default_rng(seed))
    target = np.array([0.6, 0.1, 0.35])
    ref = CooperativeIKProblem(robot, target, RELATIVE, X0)
    f_c, e_c = ref.evaluate(Xc)
    f_n, e_n = NumpyObjective(target, RELATIVE, X0, lower, upper)(Xc)
    dev_p = float(np.abs(numpy_positions(Xc) - robot.positions(Xc)).max())
    dev_f = float(np.abs(f_n - f_c).max())
    print(
        f"part 2: plain numpy SDE (written in this benchmark) vs coopik's compiled SDE, "
        f"first {points} points of each path"
    )
    print(f"check: numpy vs compiled over 300 random x: max |dp| = {dev_p:.1e} m, max |df'| = {dev_f:.1e}")
    head = (
        f"{'path':<12} {'pts':>4} {'numpy med s':>11} {'numpy G':>8} {'numpy ok':>8} {'ms/gen':>7} "
        f"{'coopik med ms':>13} {'coopik G':>8} {'ms/gen':>7} {'ratio med':>9} {'ratio mean':>10} {'ratio/gen':>9}"
    )
    print(head)
    print("-" * len(head))
    rng = np.random.default_rng(seed + 12345)
    all_np_t, all_np_g, all_np_ok, all_c_t, all_c_g = [], [], [], [], []
    for name in coopik.paths.names():
        path = coopik.paths.get(name)(PATH_POINTS)[:points]
        x_prev = X0.copy()
        t_np, g_np, ok_np = [], [], []
        for k in range(points):
            t0 = time.perf_counter()
            obj = NumpyObjective(path[k], RELATIVE, x_prev, lower, upper)
            x, e, g, ok = numpy_sde(obj, lower, upper, rng)
            t_np.append(time.perf_counter() - t0)
            g_np.append(g)
            ok_np.append(ok)
            x_prev = np.clip(x, lower, upper)
        res = sde_runs[name][0]
        t_c, g_c = res.time[:points], res.generations[:points]
        _numpy_row(name, np.array(t_np), np.array(g_np), np.array(ok_np), t_c, g_c)
        all_np_t += t_np
        all_np_g += g_np
        all_np_ok += ok_np
        all_c_t.append(t_c)
        all_c_g.append(g_c)
    _numpy_row(
        "all 4",
        np.array(all_np_t),
        np.array(all_np_g),
        np.array(all_np_ok),
        np.concatenate(all_c_t),
        np.concatenate(all_c_g),
    )
    print("ratio med = median numpy time per point / median coopik time per point (the headline figure);")
    print("ratio mean = the same with means; ratio/gen = numpy ms per generation / coopik ms per generation")
    print("(the implementation speed-up without the run-to-run spread of generation counts).")
    print("coopik figures are the part-1 SDE runs on the same points (IKSolution.time).")
    print()


def _numpy_row(name, t_np, g_np, ok_np, t_c, g_c):
    per_gen_np = t_np.sum() / max(g_np.sum(), 1)
    per_gen_c = t_c.sum() / max(g_c.sum(), 1)
    print(
        f"{name:<12} {t_np.size:>4} {np.median(t_np):>11.3f} {g_np.mean():>8.1f} {100 * ok_np.mean():>7.1f}% "
        f"{per_gen_np * 1e3:>7.3f} {np.median(t_c) * 1e3:>13.2f} {g_c.mean():>8.1f} {per_gen_c * 1e3:>7.4f} "
        f"{np.median(t_np) / np.median(t_c):>8.0f}x {t_np.mean() / t_c.mean():>9.0f}x "
        f"{per_gen_np / per_gen_c:>8.0f}x"
    )


def part_random(robot, n, seed, warm_start):
    """Part 3: n FK-sampled reachable targets solved by SDE from mid-limits."""
    rng = np.random.default_rng(seed)
    X = robot.sample(n, rng)
    P = robot.positions(X)
    t, wall, gens, found, emax = (np.empty(n) for _ in range(5))
    for i in range(n):
        t0 = time.perf_counter()
        sol = coopik.solve_ik(
            robot,
            P[i, 0],
            P[i, 1:] - P[i, 0],
            robot.middle,
            "sde",
            rng=seed + 1 + i,
            warm_start=warm_start,
            collision=False,
        )
        wall[i] = time.perf_counter() - t0
        t[i], gens[i], found[i], emax[i] = sol.time, sol.generations, sol.found, sol.errors.max()
    return t, wall, gens, found.astype(bool), emax


def print_random(rows, n):
    print(f"part 3: {n} random reachable targets (x ~ U(bounds), target = p1(x), relative = p2(x) - p1(x)),")
    print("SDE with x_prev = robot.middle, tolerance 1e-4 m")
    head = (
        f"{'warm_start':<10} {'n':>5} {'success':>8} {'median ms':>9} {'p95 ms':>9} {'mean ms':>9} "
        f"{'wall med':>9} {'mean G':>7} {'Gmax hits':>9} {'median e of misses [m]':>22}"
    )
    print(head)
    print("-" * len(head))
    for label, (t, wall, gens, found, emax) in rows:
        med, p95, mean = _stats(t)
        miss = emax[~found]
        miss_e = f"{np.median(miss):.2e}" if miss.size else "-"
        print(
            f"{label:<10} {n:>5} {100 * found.mean():>7.1f}% {_ms(med)} {_ms(p95)} {_ms(mean)} "
            f"{_ms(float(np.median(wall)))} {gens.mean():>7.1f} {int((gens >= 1000).sum()):>9} {miss_e:>22}"
        )
        med_ok = f"{np.median(t[found]) * 1e3:.2f}" if found.any() else "-"
        print(f"{'':<10} (median time of the solved ones: {med_ok} ms)")
    print()


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument(
        "--quick", action="store_true", help="smaller run: 10 path points, 3 numpy points, 100 random targets"
    )
    ap.add_argument("--warm-start", action="store_true", help="also run parts 1 and 3 with warm_start=True")
    ap.add_argument("--points", type=int, help="path points per path in part 1 (default 50, quick 10)")
    ap.add_argument("--numpy-points", type=int, help="points per path for the numpy reference (default 10, quick 3)")
    ap.add_argument("--random", type=int, help="random targets in part 3 (default 1000, quick 100)")
    ap.add_argument("--algorithms", nargs="+", help="algorithms of part 1 (default: every one in names())")
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args(argv)
    points = args.points or (10 if args.quick else 50)
    numpy_points = min(args.numpy_points or (3 if args.quick else 10), points)
    n_random = args.random or (100 if args.quick else 1000)
    algorithms = args.algorithms or names()
    if "sde" not in algorithms:
        algorithms = ["sde"] + algorithms  # part 2 compares against the SDE runs

    wall0 = time.perf_counter()
    print("bench_ik: cooperative IK of two youBots (D = 16), paper settings (N = 30, Gmax = 1000, tol 1e-4 m)")
    for line in _machine([sys.argv[0]] + argv):
        print(line)
    print(f"algorithms : {', '.join(algorithms)} (names() = {', '.join(names())})")
    print()

    robot = coopik.CooperativeRobot.youbots()
    t0 = time.perf_counter()
    _warm_up(robot, algorithms)
    print(f"warm-up (numba cache load / compilation): {time.perf_counter() - t0:.1f} s, excluded below")
    print()

    t0 = time.perf_counter()
    cold = part_paths(robot, algorithms, points, args.seed, False)
    print_paths(cold, algorithms, points, f"part 1: path tracking, warm_start=False ({time.perf_counter() - t0:.0f} s)")
    if args.warm_start:
        t0 = time.perf_counter()
        warm = part_paths(robot, algorithms, points, args.seed, True)
        print_paths(
            warm, algorithms, points, f"part 1b: path tracking, warm_start=True ({time.perf_counter() - t0:.0f} s)"
        )
        print("warm-start effect over all 4 paths (cold -> warm)")
        head = f"{'algorithm':<9} {'median ms':>19} {'mean G':>15} {'success':>17} {'motion':>17}"
        print(head)
        print("-" * len(head))
        for alg in algorithms:
            c = [cold[alg, n][0] for n in coopik.paths.names()]
            w = [warm[alg, n][0] for n in coopik.paths.names()]
            cat = lambda rs, a: np.concatenate([getattr(r, a) for r in rs])  # noqa: E731
            print(
                f"{alg:<9} {np.median(cat(c, 'time')) * 1e3:>8.2f} -> {np.median(cat(w, 'time')) * 1e3:>6.2f} "
                f"{cat(c, 'generations').mean():>6.1f} -> {cat(w, 'generations').mean():>5.1f} "
                f"{100 * cat(c, 'found').mean():>6.1f}% -> {100 * cat(w, 'found').mean():>5.1f}% "
                f"{cat(c, 'motion').mean():>7.4f} -> {cat(w, 'motion').mean():>6.4f}"
            )
        print()

    t0 = time.perf_counter()
    part_numpy(robot, numpy_points, args.seed, {n: cold["sde", n] for n in coopik.paths.names()})
    print(f"(part 2 took {time.perf_counter() - t0:.0f} s)")
    print()

    t0 = time.perf_counter()
    rows = [("False", part_random(robot, n_random, args.seed, False))]
    if args.warm_start:
        rows.append(("True", part_random(robot, n_random, args.seed, True)))
    print_random(rows, n_random)
    print(f"(part 3 took {time.perf_counter() - t0:.0f} s)")
    print()
    print(f"load avg at end: {_load()}; total wall time {time.perf_counter() - wall0:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
