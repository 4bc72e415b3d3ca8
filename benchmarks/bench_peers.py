"""coopik beside two peer IK solvers, TRAC-IK and Pink, in one process on the same points.

The robot is the paper's pair of KUKA youBots (``CooperativeRobot.youbots()``, D = 16). The
two bases share nothing, so the peers solve each robot alone for its own end-effector target:

* **TRAC-IK** through PyPI ``pytracik`` (the ``pytracik.TRAC_IK`` extension type and its
  ``pytracik.ik`` function), one solver per chain ``world -> mm1_tool`` and
  ``world -> mm2_tool``, solve type Speed, TRAC-IK's default timeout (5 ms). That binding
  takes a full 6-D pose and no tolerance bounds, so each chain gets three extra revolute
  joints of zero length after its tool frame (a free "wrist", axes x, y, z): the orientation
  costs nothing and only the position counts, as for the other solvers. The target
  orientation is the start's, so the extra joints start at 0. Its joint limits are set to
  ``robot.bounds`` in double precision (TRAC-IK reads URDF limits as float32).
* **Pink** (PyPI ``pin-pink``) on the whole model with two position-only ``FrameTask``s
  (orientation cost 0), QP solver ``daqp`` through ``qpsolvers``: per point,
  ``pink.solve_ik(configuration, tasks, dt, solver="daqp")`` and
  ``configuration.integrate_inplace(v, dt)`` until both errors are below the peer tolerance
  or an iteration cap. Pink's default limits (ConfigurationLimit + VelocityLimit from the
  URDF) apply; with dt = 1 s the velocity limit caps one iteration at the URDF velocity x 1 s.
* **coopik**: ``track_path`` per path (``result.time`` per point, and the wall time of the
  whole call / M) and a Python loop of warm ``solve_ik`` calls (wall time per call), for
  each algorithm of ``--algorithms``.

Workloads (the same targets and starts for every solver):

1. The paper's four paths (sinusoidal, circular, trapezoidal, rose; M points of the 200-point
   paths), master target p1*(k), follower p2* = p1* + (0, -0.5, 0), from the paper's x0;
   point k starts from the solution of point k-1 (clipped into the bounds).
2. ``--cold N`` FK-sampled targets: x uniform in the bounds (fixed seed), targets = FK(x),
   every solve from ``robot.middle``; coopik solves with tolerance 1e-6 m and rng = i for
   target i. Success = both errors <= 1e-6 m and x within the bounds (inclusive).

Every error is computed here with coopik's FK (``robot.positions``), the same for everyone.
Times are wall times per point including the Python call; a warm-up call per solver comes
first, so numba compilation is not timed. This is a script, not a test: it asserts nothing.

Run:  pip install -e ".[bench]" && python benchmarks/bench_peers.py [--quick] [--algorithms sde]
"""

from __future__ import annotations

import argparse
import importlib.metadata
import inspect
import itertools
import os
import platform
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

import coopik

PI = np.pi
X0 = np.array([0.0, 0.0, 0.0, 0.0, PI / 2, -PI / 2, PI / 2, 0.0, 0.0, -0.5, 0.0, 0.0, PI / 2, -PI / 2, PI / 2, 0.0])
RELATIVE = np.array([[0.0, -0.5, 0.0]])  # p2* - p1*
PATHS = ("sinusoidal", "circular", "trapezoidal", "rose")
PATH_POINTS = 200  # the paths are sampled at the paper's spacing, then cut to --points
TOLERANCE = {"hybrid": 1e-9, "lm": 1e-9, "sde": 1e-4}  # coopik's stop tolerance per algorithm [m]
COLD_SUCCESS = 1e-6  # [m] success threshold of workload 2
ROOT_LINK = "world"
PINK_DT = 1.0  # [s] Pink's integration step (static IK: it only scales the velocity limit)
PINK_MAX_ITERATIONS = 100
COLD_SEED = 12345

Solve = Callable[[np.ndarray, np.ndarray], np.ndarray]  # (targets (n_ee, 3), x_start (D,)) -> x (D,)


# ---- solver adapters: each returns solve(targets, x_start) -> x -----------------------------


def chain_indices(robot: coopik.CooperativeRobot, frame: str) -> np.ndarray:
    """Indices into x of the joints from the root to ``frame``, root first."""
    model = robot.model
    joint = model.frames[model.getFrameId(frame)].parentJoint
    ids = [j for j in model.supports[joint] if j > 0]
    return np.array([i for j in ids for i in range(model.joints[j].idx_v, model.joints[j].idx_v + model.joints[j].nv)])


def free_wrist_urdf(xml: str, tips: list[str]) -> tuple[str, list[str]]:
    """The URDF with three zero-length revolute joints (x, y, z) after each tip; returns the
    new XML and the new tip links."""
    extra, new_tips = [], []
    for tip in tips:
        parent = tip
        for axis, xyz in zip("xyz", ("1 0 0", "0 1 0", "0 0 1")):
            child = f"{tip}_free_{axis}"
            extra.append(
                f'<link name="{child}"/><joint name="{child}_joint" type="revolute"><parent link="{parent}"/>'
                f'<child link="{child}"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="{xyz}"/>'
                f'<limit lower="{-PI!r}" upper="{PI!r}" effort="1" velocity="1"/></joint>'
            )
            parent = child
        new_tips.append(parent)
    head, tail = xml.rsplit("</robot>", 1)
    return head + "\n".join(extra) + "\n</robot>" + tail, new_tips


def make_tracik(robot: coopik.CooperativeRobot, tolerance: float) -> Solve:
    """TRAC-IK (pytracik), one solver per end-effector chain, position only (free wrist)."""
    import pytracik

    xml, tips = free_wrist_urdf(robot.source.xml, robot.end_effectors)
    # TRAC-IK accepts a pose when every twist component is within epsilon: tol / sqrt(3)
    # bounds the position error norm by tol
    epsilon = tolerance / np.sqrt(3.0)
    lower, upper = robot.bounds
    solvers, chains = [], []
    for ee, tip in zip(robot.end_effectors, tips):
        idx = chain_indices(robot, ee)
        s = pytracik.TRAC_IK(ROOT_LINK, tip, xml, tracik_default_timeout(), epsilon, pytracik.SolveType.Speed)
        if pytracik.get_num_joints(s) != idx.size + 3:
            raise RuntimeError(
                f"TRAC-IK chain {ROOT_LINK} -> {tip} has {pytracik.get_num_joints(s)} joints, expected {idx.size + 3}"
            )
        pytracik.set_joint_limits(s, list(lower[idx]) + [-PI] * 3, list(upper[idx]) + [PI] * 3)
        solvers.append(s)
        chains.append(idx)
    free = np.zeros(3)

    def solve(targets: np.ndarray, x_start: np.ndarray) -> np.ndarray:
        _, R = robot.placements(x_start)
        x = x_start.copy()
        for k, (s, idx) in enumerate(zip(solvers, chains)):
            qx, qy, qz, qw = pin.Quaternion(R[0, k]).coeffs()
            r = pytracik.ik(s, np.concatenate([x_start[idx], free]), *targets[k], qx, qy, qz, qw)
            if r[0] >= 0:  # else: no solution within the timeout, this chain stays at its start
                x[idx] = r[1 : 1 + idx.size]
        return x

    return solve


def tracik_default_timeout() -> float:
    from trac_ik import TracIK

    return float(inspect.signature(TracIK.__init__).parameters["timeout"].default)


def make_pink(robot: coopik.CooperativeRobot, tolerance: float, max_iterations: int = PINK_MAX_ITERATIONS) -> Solve:
    """Pink differential IK on the whole model, two position-only FrameTasks, daqp."""
    import pink
    from pink.exceptions import NoSolutionFound
    from pink.tasks import FrameTask

    model = robot.model
    configuration = pink.Configuration(model, model.createData(), robot.to_q(robot.middle))
    tasks = [FrameTask(ee, position_cost=1.0, orientation_cost=0.0) for ee in robot.end_effectors]

    def error(targets):
        return max(
            np.linalg.norm(configuration.get_transform_frame_to_world(t.frame).translation - p)
            for t, p in zip(tasks, targets)
        )

    def solve(targets: np.ndarray, x_start: np.ndarray) -> np.ndarray:
        configuration.update(robot.to_q(x_start))
        for task, p in zip(tasks, targets):
            task.set_target(pin.SE3(np.eye(3), p))
        for _ in range(max_iterations):
            if error(targets) < tolerance:
                break
            try:
                v = pink.solve_ik(configuration, tasks, PINK_DT, solver="daqp")
            except NoSolutionFound:
                break
            configuration.integrate_inplace(v, PINK_DT)
        return robot.from_q(configuration.q)

    return solve


def make_coopik(robot: coopik.CooperativeRobot, algorithm: str, tolerance: float) -> Solve:
    """coopik.solve_ik; call i uses rng=i."""
    objective = coopik.ProblemSettings(tolerance=tolerance)
    calls = itertools.count()

    def solve(targets: np.ndarray, x_start: np.ndarray) -> np.ndarray:
        sol = coopik.solve_ik(
            robot,
            targets[0],
            targets[1:] - targets[0],
            x_start,
            algorithm=algorithm,
            rng=next(calls),
            objective=objective,
            collision=False,  # the peers have no collision avoidance
        )
        return sol.x

    return solve


# ---- workloads -----------------------------------------------------------------------------


@dataclass
class Run:
    X: np.ndarray  # (M, D) solutions
    times: np.ndarray  # (M,) time per point [s]
    wall_mean: float  # mean wall time per point [s]


def run_points(robot, solve: Solve, targets: np.ndarray, x0: np.ndarray, warm: bool) -> Run:
    """Solve targets (M, n_ee, 3) one by one from x0 (cold) or from the previous solution (warm)."""
    lower, upper = robot.bounds
    X, times = np.empty((len(targets), robot.dof)), np.empty(len(targets))
    x_start = x0
    for k, target in enumerate(targets):
        t0 = time.perf_counter()
        X[k] = solve(target, x_start)
        times[k] = time.perf_counter() - t0
        if warm:  # as track_path: a slightly infeasible solution must not make the next start invalid
            x_start = np.clip(X[k], lower, upper)
    return Run(X, times, float(times.mean()))


def run_track_path(robot, algorithm: str, tolerance: float, path: np.ndarray) -> Run:
    t0 = time.perf_counter()
    res = coopik.track_path(
        robot,
        path,
        RELATIVE,
        X0,
        algorithm=algorithm,
        rng=0,
        progress=False,
        collision=False,
        objective=coopik.ProblemSettings(tolerance=tolerance),
    )
    wall = time.perf_counter() - t0
    return Run(np.asarray(res.x), np.asarray(res.time), wall / len(path))


def path_targets(name: str, points: int) -> np.ndarray:
    master = coopik.paths.get(name)(PATH_POINTS)[:points]
    return master[:, None, :] + np.vstack([np.zeros((1, 3)), RELATIVE])[None]  # (M, n_ee, 3)


@dataclass
class Metrics:
    times: np.ndarray
    wall_mean: float
    errors: np.ndarray  # (M, n_ee) [m]
    motion: np.ndarray  # (M,) ||x(k) - x(k-1)||, x(-1) = the start
    steps: np.ndarray  # (M-1,) max_j |x_j(k) - x_j(k-1)|, k >= 1
    violation: np.ndarray  # (M,) largest amount outside the bounds

    @staticmethod
    def of(robot, run: Run, targets: np.ndarray, x0: np.ndarray) -> Metrics:
        lower, upper = robot.bounds
        errors = np.linalg.norm(robot.positions(run.X) - targets, axis=2)
        delta = np.diff(np.vstack([x0, run.X]), axis=0)
        violation = np.maximum(np.maximum(lower - run.X, run.X - upper).max(axis=1), 0.0)
        return Metrics(
            run.times, run.wall_mean, errors, np.linalg.norm(delta, axis=1), np.abs(delta[1:]).max(axis=1), violation
        )

    @staticmethod
    def pool(parts: list[Metrics]) -> Metrics:
        cat = lambda a: np.concatenate([getattr(m, a) for m in parts])  # noqa: E731
        walls = np.array([m.wall_mean * m.times.size for m in parts])
        return Metrics(
            cat("times"),
            float(walls.sum() / sum(m.times.size for m in parts)),
            cat("errors"),
            cat("motion"),
            cat("steps"),
            cat("violation"),
        )


# ---- printing ------------------------------------------------------------------------------


def table(head: list[str], rows: list[list[str]]) -> None:
    """A markdown table: the first column left-aligned, the others right-aligned."""
    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(head)]

    def line(cells):
        return "| " + " | ".join(c.rjust(w) if i else c.ljust(w) for i, (c, w) in enumerate(zip(cells, widths))) + " |"

    print(line(head))
    print("|" + "|".join(("-" * (w + 1) + ":") if i else ("-" * (w + 2)) for i, w in enumerate(widths)) + "|")
    for r in rows:
        print(line(r))
    print()


def ms(t: float) -> str:
    return f"{t * 1e3:.3f}"


def versions() -> str:
    names = ["coopik", "numpy", "numba", "pin", "pytracik", "pin-pink", "daqp", "qpsolvers"]
    out = []
    for n in names:
        try:
            out.append(f"{n} {importlib.metadata.version(n)}")
        except importlib.metadata.PackageNotFoundError:
            out.append(f"{n} (not installed)")
    return ", ".join(out)


def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            return next(ln.split(":", 1)[1].strip() for ln in f if ln.startswith("model name"))
    except (OSError, StopIteration):
        return platform.processor() or platform.machine()


def load() -> str:
    return ", ".join(f"{v:.2f}" for v in os.getloadavg())


def motion_after_first(parts: dict[str, Metrics]) -> float:
    """Mean motion over every path point but each path's first (the jump from x0)."""
    return float(np.concatenate([m.motion[1:] for m in parts.values()]).mean())


def print_paths(pooled: dict[str, Metrics], per_path: dict[str, dict[str, Metrics]], ref: str | None, points: int):
    print(f"## Workload 1: the four paper paths, {points} points each, warm-started from the previous solution\n")
    ref_t = float(np.median(pooled[ref].times)) if ref else None
    head = [
        "solver",
        "median [ms]",
        "p95 [ms]",
        "mean wall [ms]",
        "RMS error [m]",
        "max error [m]",
        "mean motion",
        "max joint step (k>1)",
        "max limit violation",
        f"median / {ref or '-'}",
    ]
    rows = []
    for name, m in pooled.items():
        med = float(np.median(m.times))
        rows.append(
            [
                name,
                ms(med),
                ms(float(np.percentile(m.times, 95))),
                ms(m.wall_mean),
                f"{np.sqrt(np.mean(m.errors**2)):.1e}",
                f"{m.errors.max():.1e}",
                f"{m.motion.mean():.4f}",
                f"{m.steps.max():.4f}",
                f"{m.violation.max():.1e}",
                f"{med / ref_t:.3g}" if ref_t else "-",
            ]
        )
    table(head, rows)
    print("time per point: wall time of one solve including the Python call; for the track_path rows")
    print("median/p95 are result.time (the solver's own time) and mean wall = wall time of the call / M.")
    print("RMS / max error over all points and both end-effectors; motion = ||x(k) - x(k-1)|| with x(-1) = x0;")
    print(f"ratios: median time / median of {ref or '(no coopik run)'}.\n")
    if "Pink" in pooled:
        pink = pooled["Pink"]
        for name, m in pooled.items():
            if name.startswith("coopik"):
                print(
                    f"mean motion of {name} = {100 * m.motion.mean() / pink.motion.mean():.1f} % of Pink's "
                    f"(points k >= 1 only, without the jump from x0: "
                    f"{100 * motion_after_first(per_path[name]) / motion_after_first(per_path['Pink']):.1f} %)"
                )
        print()
    print("per path: median time [ms] / max error [m] / mean motion\n")
    table(
        ["solver"] + list(PATHS),
        [
            [name]
            + [
                f"{ms(float(np.median(m.times)))} / {m.errors.max():.1e} / {m.motion.mean():.4f}"
                for m in per_path[name].values()
            ]
            for name in pooled
        ],
    )


def print_cold(cold: dict[str, Metrics], ref: str | None, n: int):
    print(f"## Workload 2: {n} cold FK-sampled targets, every solve from robot.middle\n")
    ref_t = float(np.median(cold[ref].times)) if ref else None
    head = [
        "solver",
        "success",
        "within 1e-4 m",
        "median [ms]",
        "p95 [ms]",
        "mean [ms]",
        "median error [m]",
        "max limit violation",
        f"median / {ref or '-'}",
    ]
    rows = []
    for name, m in cold.items():
        worst = m.errors.max(axis=1)
        ok = (worst <= COLD_SUCCESS) & (m.violation <= 0.0)
        med = float(np.median(m.times))
        loose = (worst <= 1e-4) & (m.violation <= 0.0)
        rows.append(
            [
                name,
                f"{100 * ok.mean():.1f} %",
                f"{100 * loose.mean():.1f} %",
                ms(med),
                ms(float(np.percentile(m.times, 95))),
                ms(float(m.times.mean())),
                f"{np.median(worst):.1e}",
                f"{m.violation.max():.1e}",
                f"{med / ref_t:.3g}" if ref_t else "-",
            ]
        )
    table(head, rows)
    print(f"success = both errors <= {COLD_SUCCESS:g} m and x within the bounds; time = wall time per target.\n")


def print_targets(pooled: dict[str, Metrics], cold: dict[str, Metrics], alg: str) -> None:
    """PASS/MISS against the figures the precise-solver issue asks of coopik's ``alg``."""
    track, call, cold_run = (
        pooled.get(f"coopik {alg} track_path"),
        pooled.get(f"coopik {alg} solve_ik"),
        cold.get(f"coopik {alg}"),
    )
    tracik, pink = pooled.get("TRAC-IK"), pooled.get("Pink")
    if track is None or call is None or cold_run is None:
        return
    checks = [
        (
            f"every path point within {TOLERANCE.get(alg, 1e-4):g} m",
            track.errors.max() <= TOLERANCE.get(alg, 1e-4),
            f"max {track.errors.max():.1e} m",
        ),
        ("no limit violation", track.violation.max() <= 0.0, f"max {track.violation.max():.1e}"),
        ("no joint step above 0.02 after the first point", track.steps.max() <= 0.02, f"max {track.steps.max():.4f}"),
    ]
    if pink is not None:
        ratio = track.motion.mean() / pink.motion.mean()
        checks.append(("mean motion at most 0.5 % above Pink's", ratio <= 1.005, f"{100 * ratio:.2f} % of Pink's"))
    if tracik is not None:
        per_point = float(np.median(tracik.times))
        checks.append(
            (
                "track_path wall per point at least 10x below TRAC-IK's",
                track.wall_mean * 10 <= per_point,
                f"{track.wall_mean * 1e3:.4f} ms vs TRAC-IK {per_point * 1e3:.3f} ms ({per_point / track.wall_mean:.1f}x)",
            )
        )
    call_t = float(np.median(call.times))
    checks.append(("one warm solve_ik call <= 0.05 ms", call_t <= 5e-5, f"median {call_t * 1e3:.4f} ms"))
    if tracik is not None:
        one_robot = float(np.median(tracik.times)) / 2  # the adapter solves the two chains one after the other
        checks.append(
            (
                "... and below a TRAC-IK call for one robot",
                call_t < one_robot,
                f"TRAC-IK ~{one_robot * 1e3:.4f} ms per robot",
            )
        )
    worst = cold_run.errors.max(axis=1)
    share = float(((worst <= COLD_SUCCESS) & (cold_run.violation <= 0.0)).mean())
    median = float(np.median(cold_run.times))
    checks.append(
        (
            f"cold targets all within {COLD_SUCCESS:g} m, median <= 0.1 ms",
            share == 1.0 and median <= 1e-4,
            f"{100 * share:.1f} %, median {median * 1e3:.3f} ms",
        )
    )
    print(f"## coopik {alg} against the precise-solver issue's figures\n")
    for what, ok, measured in checks:
        print(f"{'PASS' if ok else 'MISS'}  {what}: {measured}")
    print()


# ---- main ----------------------------------------------------------------------------------


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--points", type=int, help="points per path (default 200, quick 20)")
    ap.add_argument("--cold", type=int, help="cold FK-sampled targets (default 1000, quick 50)")
    ap.add_argument("--quick", action="store_true", help="--points 20 --cold 50")
    ap.add_argument("--algorithms", nargs="+", default=["hybrid", "sde"], help="coopik algorithms (default hybrid sde)")
    ap.add_argument(
        "--peer-tol", type=float, default=1e-6, help="position tolerance of TRAC-IK and Pink [m] (default 1e-6)"
    )
    args = ap.parse_args(argv)
    points = args.points or (20 if args.quick else PATH_POINTS)
    n_cold = args.cold or (50 if args.quick else 1000)

    wall0 = time.perf_counter()
    print("# bench_peers: coopik vs TRAC-IK vs Pink, two youBots (D = 16)\n")
    print(f"command : python {' '.join([sys.argv[0]] + list(argv))}")
    print(f"machine : {cpu_model()}, {os.cpu_count()} cores, python {platform.python_version()}")
    print(f"versions: {versions()}")
    print(f"load avg: {load()} (1, 5, 15 min) at start\n")

    robot = coopik.CooperativeRobot.youbots()
    first = path_targets(PATHS[0], 1)[0]
    adapters: dict[str, Solve] = {}  # built once, warmed up by one untimed call
    for name, make in (("TRAC-IK", make_tracik), ("Pink", make_pink)):
        try:
            adapters[name] = make(robot, args.peer_tol)
        except ImportError as err:
            print(f'note: {name} skipped ({err}); install the peers with: pip install -e ".[bench]"')
            continue
        adapters[name](first, X0)
    coopik_algs: list[tuple[str, float]] = []
    tracked: list[str] = []  # the algorithms that track_path accepts too
    for alg in args.algorithms:
        tol = TOLERANCE.get(alg, 1e-4)
        try:  # warm-up: numba compilation / cache load
            make_coopik(robot, alg, tol)(first, X0)
        except coopik.CoopikError as err:
            print(f"note: coopik algorithm '{alg}' skipped ({err})")
            continue
        coopik_algs.append((alg, tol))
        adapters[f"coopik {alg} solve_ik"] = make_coopik(robot, alg, tol)
        try:
            run_track_path(robot, alg, tol, first[None, 0])
            tracked.append(alg)
        except coopik.CoopikError as err:
            print(f"note: coopik track_path with '{alg}' skipped ({err})")
    print(
        f"TRAC-IK : pytracik, Speed, timeout {tracik_default_timeout() * 1e3:g} ms (its default), "
        f"epsilon {args.peer_tol / np.sqrt(3):.2g} per twist component, free wrist (position only)"
    )
    print(
        f"Pink    : daqp, default limits, dt {PINK_DT:g} s, stop at {args.peer_tol:g} m or {PINK_MAX_ITERATIONS} iterations"
    )
    print(
        "coopik  : "
        + ", ".join(f"{a} (tolerance {t:g} m on the paths, {COLD_SUCCESS:g} m cold)" for a, t in coopik_algs)
    )
    print()
    ref = f"coopik {coopik_algs[0][0]}" if coopik_algs else None

    # workload 1
    t0 = time.perf_counter()
    per_path: dict[str, dict[str, Metrics]] = {}
    for path in PATHS:
        targets = path_targets(path, points)
        runs = {name: run_points(robot, solve, targets, X0, warm=True) for name, solve in adapters.items()}
        for alg, tol in coopik_algs:
            if alg in tracked:
                runs[f"coopik {alg} track_path"] = run_track_path(robot, alg, tol, targets[:, 0])
        for name, run in runs.items():
            per_path.setdefault(name, {})[path] = Metrics.of(robot, run, targets, X0)
    coopik_rows = [f"coopik {a} {how}" for a, _ in coopik_algs for how in ("track_path", "solve_ik")]
    order = [n for n in adapters if not n.startswith("coopik")] + [n for n in coopik_rows if n in per_path]
    per_path = {name: per_path[name] for name in order}
    pooled = {name: Metrics.pool(list(parts.values())) for name, parts in per_path.items()}
    print_paths(pooled, per_path, f"{ref} solve_ik" if ref else None, points)
    print(f"(workload 1 took {time.perf_counter() - t0:.0f} s)\n")

    # workload 2: the same adapters, coopik's aiming at the success threshold, rng = i for target i
    t0 = time.perf_counter()
    X = robot.sample(n_cold, np.random.default_rng(COLD_SEED))
    targets = robot.positions(X)
    for alg, _ in coopik_algs:
        del adapters[f"coopik {alg} solve_ik"]
        adapters[f"coopik {alg}"] = make_coopik(robot, alg, COLD_SUCCESS)
    cold = {
        name: Metrics.of(robot, run_points(robot, solve, targets, robot.middle, warm=False), targets, robot.middle)
        for name, solve in adapters.items()
    }
    print_cold(cold, ref, n_cold)
    print(f"(workload 2 took {time.perf_counter() - t0:.0f} s)\n")
    if coopik_algs:
        print_targets(pooled, cold, coopik_algs[0][0])

    print(f"load avg: {load()} at end; total {time.perf_counter() - wall0:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
