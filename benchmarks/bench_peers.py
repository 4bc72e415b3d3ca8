"""coopik beside its peers (TRAC-IK, Pink, PlaCo, mink) on the same points, in one run.

The robot is the paper's pair of KUKA youBots (``CooperativeRobot.youbots()``, D = 16; each base
is a prismatic x, a prismatic y and a revolute theta joint of the URDF, so every solver sees one
fixed-base tree). What each solver does:

* **TRAC-IK** through PyPI ``pytracik`` (the ``pytracik.TRAC_IK`` extension type and its
  ``pytracik.ik`` function), one solver per chain ``world -> mm1_tool`` and
  ``world -> mm2_tool`` (the bases share nothing, so each robot is solved alone), solve type
  Speed, TRAC-IK's default timeout (5 ms). That binding takes a full 6-D pose and no tolerance
  bounds, so each chain gets three extra revolute joints of zero length after its tool frame (a
  free "wrist", axes x, y, z): the orientation costs nothing and only the position counts, as
  for the other solvers. The target orientation is the start's, so the extra joints start at 0.
  Its joint limits are set to ``robot.bounds`` in double precision (TRAC-IK reads URDF limits as
  float32). Stops at ``--peer-tol`` (1e-6 m). Its timeout is wall-clock time, so load changes
  its results.
* **Pink** (PyPI ``pin-pink``) on the whole model with two position-only ``FrameTask``s
  (orientation cost 0), QP solver ``daqp`` through ``qpsolvers``: per point,
  ``pink.solve_ik(configuration, tasks, dt, solver="daqp")`` and
  ``configuration.integrate_inplace(v, dt)`` until both errors are below ``--peer-tol``
  (1e-6 m) or 100 iterations. Pink's default limits (ConfigurationLimit + VelocityLimit from the
  URDF) apply; with dt = 1 s the velocity limit caps one iteration at the URDF velocity x 1 s.
* **PlaCo** (PyPI ``placo``, Rhoban's C++ whole-body QP IK) in its own venv, because it pins an
  older Pinocchio (``pin==3.8.0``; ``benchmarks/peers/requirements-placo.txt``): run as a
  subprocess with that venv's Python (``--placo-python``), script
  ``benchmarks/peers/placo_worker.py``. ``placo.RobotWrapper`` on the URDF coopik expanded
  (written to a temporary file), collisions ignored; PlaCo always adds a free-flyer root, which
  ``solver.mask_fbase(True)`` holds at the identity. One ``KinematicsSolver`` for the pair, two
  ``add_position_task``s (PlaCo's defaults: soft, weight 1), joint limits on and set to
  ``robot.bounds``, velocity limits off; per point the targets and the start are set, then
  ``robot.update_kinematics()`` and ``solver.solve(True)`` in turn until both position errors
  are at most the precise tolerance (1e-9 m on the paths, the workload's 1e-6 m on cold targets)
  or 100 solves.
* **mink** (PyPI ``mink``, differential IK on MuJoCo) in its own venv too (it needs MuJoCo;
  ``benchmarks/peers/requirements-mink.txt``, ``--mink-python``, script
  ``benchmarks/peers/mink_worker.py``): MuJoCo compiles the same URDF (fixed links kept as
  bodies), two ``FrameTask``s on the tool bodies (position cost 1, orientation 0),
  ``ConfigurationLimit`` with its defaults, ``daqp``, dt = 1 s; iterated like PlaCo, to the same
  tolerances, at most 100 steps.
* **coopik**, for each algorithm of ``--algorithms``: ``track_path`` per path (one compiled
  call for the whole path, timed as a whole), a bound ``coopik.Problem``
  (``coopik.bind(robot, collision=False)`` once, then ``problem.solve(target, relative, x_prev)``
  per point) and a Python loop of ``coopik.solve_ik`` calls, point k of a path with rng = k.
  Tolerance 1e-9 m for ``hybrid`` and ``lm`` (their default), the paper's 1e-4 m for the
  population algorithms; collision avoidance off (no peer has it).

PlaCo and mink time themselves, in their own process, per point with ``time.perf_counter``
around the same work the in-process adapters time (set the targets and the start, iterate, read
the answer), after an untimed warm-up on the first path's first points; targets, starts and
answers go through a temporary ``.npz`` file (``benchmarks/peers/worker_io.py``). Either is
skipped, with the reason printed, when its Python is not there.

Timing of workload 1: every solver makes ``--repeats`` passes (default 3) over each path, the
same way each time. A point's time is the median over the passes of its solve's wall time; the
*wall per point* of a path is the median pass's wall time / M: for ``track_path`` the whole
call's (``result.time``, the solver's own time per point inside the call, gives its median and
p95 columns), for the others the sum of their per-point times. The answers are the last pass's
(TRAC-IK's can differ between passes: its timeout is wall-clock time).

Workloads (the same targets and starts for every solver):

1. The paper's four paths (sinusoidal, circular, trapezoidal, rose; M points of the 200-point
   paths), master target p1*(k), follower p2* = p1* + (0, -0.5, 0), from the paper's x0;
   point k starts from the solution of point k-1 (clipped into the bounds).
2. ``--cold N`` FK-sampled targets: x uniform in the bounds (fixed seed), targets = FK(x),
   every solve from ``robot.middle``; coopik solves with tolerance 1e-6 m and rng = i for
   target i. Success = both errors <= 1e-6 m and x within the bounds (inclusive).

Every error is computed here with coopik's FK (``robot.positions``), the same for everyone,
the subprocess peers' answers included. Times are wall times per point including the Python
call; a warm-up call per solver comes first, so numba compilation is not timed. The run ends
with PASS/MISS lines against the precise-solver issue's figures and issue 18's (against PlaCo).
This is a script, not a test: it asserts nothing.

Run:  pip install -e ".[bench]" && python benchmarks/bench_peers.py [--quick] [--placo-python PATH]
"""

from __future__ import annotations

import argparse
import importlib.metadata
import inspect
import itertools
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin
from peers import worker_io
from timing import machine_lines

import coopik

PI = np.pi
X0 = np.array([0.0, 0.0, 0.0, 0.0, PI / 2, -PI / 2, PI / 2, 0.0, 0.0, -0.5, 0.0, 0.0, PI / 2, -PI / 2, PI / 2, 0.0])
RELATIVE = np.array([[0.0, -0.5, 0.0]])  # p2* - p1*
PATHS = ("sinusoidal", "circular", "trapezoidal", "rose")
PATH_POINTS = 200  # the paths are sampled at the paper's spacing, then cut to --points
TOLERANCE = {"hybrid": 1e-9, "lm": 1e-9, "sde": 1e-4}  # coopik's stop tolerance per algorithm [m]
PRECISE = 1e-9  # [m] PlaCo's and mink's tolerance on the paths (coopik hybrid's)
COLD_SUCCESS = 1e-6  # [m] success threshold of workload 2
ROOT_LINK = "world"
PINK_DT = 1.0  # [s] Pink's integration step (static IK: it only scales the velocity limit)
PINK_MAX_ITERATIONS = 100
SUBPROCESS_MAX_ITERATIONS = 100  # PlaCo's solves / mink's steps per point at most
SUBPROCESS_TIMEOUT = 600.0  # [s]
COLD_SEED = 12345
PEERS_DIR = Path(__file__).resolve().parent / "peers"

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


class Numbered:
    """A coopik adapter whose call i uses rng = i, from 0 again after :meth:`reset` (each pass)."""

    def __init__(self, solve: Callable[[np.ndarray, np.ndarray, int], np.ndarray]) -> None:
        """Wrap ``solve(targets, x_start, rng)``."""
        self._solve = solve
        self._calls = itertools.count()

    def reset(self) -> None:
        """Number the calls from 0 again."""
        self._calls = itertools.count()

    def __call__(self, targets: np.ndarray, x_start: np.ndarray) -> np.ndarray:
        """Solve one point: (targets (n_ee, 3), x_start (D,)) -> x (D,)."""
        return self._solve(targets, x_start, next(self._calls))


def make_coopik(robot: coopik.CooperativeRobot, algorithm: str, tolerance: float) -> Numbered:
    """coopik.solve_ik; call i uses rng=i."""
    objective = coopik.ProblemSettings(tolerance=tolerance)

    def solve(targets: np.ndarray, x_start: np.ndarray, rng: int) -> np.ndarray:
        sol = coopik.solve_ik(
            robot,
            targets[0],
            targets[1:] - targets[0],
            x_start,
            algorithm=algorithm,
            rng=rng,
            objective=objective,
            collision=False,  # the peers have no collision avoidance
        )
        return sol.x

    return Numbered(solve)


def make_problem(robot: coopik.CooperativeRobot, algorithm: str, tolerance: float) -> Numbered:
    """A ``coopik.Problem`` bound once (collision off); call i is ``problem.solve(..., rng=i)``."""
    problem = coopik.bind(
        robot, algorithm=algorithm, objective=coopik.ProblemSettings(tolerance=tolerance), collision=False
    )

    def solve(targets: np.ndarray, x_start: np.ndarray, rng: int) -> np.ndarray:
        return problem.solve(targets[0], targets[1:] - targets[0], x_start, rng=rng).x

    return Numbered(solve)


# ---- peers in their own venvs --------------------------------------------------------------


@dataclass
class SubprocessPeer:
    """A peer run by its own venv's Python on ``benchmarks/peers/<worker>`` (see ``worker_io``)."""

    name: str
    worker: str
    option: str  # the command-line option naming its Python
    env: str  # the environment variable that does, when the option is not given
    venv: str  # the conventional venv folder under benchmarks/peers/
    requirements: str
    python: str | None = None
    versions: str = ""
    skipped: str | None = None
    runs: dict[str, Run] = field(default_factory=dict)
    iterations: dict[str, np.ndarray] = field(default_factory=dict)
    seconds: float = 0.0

    def resolve(self, given: str | None) -> None:
        """Choose the Python: the option, else the environment variable, else the conventional venv."""
        python = given if given is not None else os.environ.get(self.env) or str(PEERS_DIR / self.venv / "bin/python")
        if not python:
            self.skipped = f"{self.option} '' asks to skip it"
        elif not Path(python).exists():
            self.skipped = (
                f"no Python at {python}; create it with: python3 -m venv benchmarks/peers/{self.venv} && "
                f"benchmarks/peers/{self.venv}/bin/pip install -r benchmarks/peers/{self.requirements}"
                f" (or pass {self.option} PATH, or set {self.env})"
            )
        else:
            self.python = python

    def run(self, robot: coopik.CooperativeRobot, jobs: dict[str, worker_io.Job]) -> None:
        """Solve ``jobs`` (name -> targets, start, warm, tolerance, max iterations) in the peer's process."""
        if self.python is None:
            return
        lower, upper = robot.bounds
        with tempfile.TemporaryDirectory(prefix=f"bench_peers_{self.name.lower()}_") as tmp:
            urdf = os.path.join(tmp, "robots.urdf")
            with open(urdf, "w") as f:
                f.write(robot.source.xml)
            request = worker_io.Request(urdf, list(robot.joint_names), list(robot.end_effectors), lower, upper, jobs)
            worker_io.write_request(os.path.join(tmp, "request.npz"), request)
            t0 = time.perf_counter()
            try:
                done = subprocess.run(
                    [self.python, str(PEERS_DIR / self.worker), "request.npz", "response.npz"],
                    cwd=tmp,
                    capture_output=True,
                    text=True,
                    timeout=SUBPROCESS_TIMEOUT,
                )
            except (OSError, subprocess.TimeoutExpired) as err:
                self.skipped = f"{self.python} {self.worker} did not run: {err}"
                return
            self.seconds = time.perf_counter() - t0
            if done.returncode != 0:
                last = (done.stderr.strip().splitlines() or ["(no output)"])[-1]
                self.skipped = f"{self.worker} exited with {done.returncode}: {last}"
                return
            with np.load(os.path.join(tmp, "response.npz")) as out:
                self.versions = str(out["versions"])
                fk = out["fk_start"]
                for j, name in enumerate(jobs):
                    self.runs[name] = Run.of_passes(out[f"x_{j}"], out[f"times_{j}"])
                    self.iterations[name] = out[f"iterations_{j}"]
        start = next(iter(jobs.values()))[1]  # the first job's start
        mismatch = float(np.abs(fk - robot.positions(start[None])[0]).max())
        if mismatch > 1e-9:  # the peer's model is not coopik's: its answers would not be comparable
            self.skipped = f"its forward kinematics differs from coopik's by {mismatch:.1e} m at the first start"
            self.runs.clear()


def subprocess_peers() -> list[SubprocessPeer]:
    """PlaCo and mink, each in its own venv."""
    return [
        SubprocessPeer(
            "PlaCo", "placo_worker.py", "--placo-python", "COOPIK_PLACO_PYTHON", ".venv-placo", "requirements-placo.txt"
        ),
        SubprocessPeer(
            "mink", "mink_worker.py", "--mink-python", "COOPIK_MINK_PYTHON", ".venv-mink", "requirements-mink.txt"
        ),
    ]


# ---- workloads -----------------------------------------------------------------------------


@dataclass
class Run:
    """One solver's answers to one workload's points."""

    X: np.ndarray  # (M, D) solutions
    times: np.ndarray  # (M,) time per point [s]
    wall_mean: float  # wall time per point [s]: the median pass's (or track_path call's) wall time / M

    @staticmethod
    def of_passes(X: np.ndarray, times: np.ndarray) -> Run:
        """The run of ``times`` (passes, M): per point the median over the passes, and the median
        pass's wall time / M."""
        return Run(X, np.median(times, axis=0), float(np.median(times.sum(axis=1))) / times.shape[1])


def run_points(
    robot: coopik.CooperativeRobot, solve: Solve, targets: np.ndarray, x0: np.ndarray, warm: bool, passes: int = 1
) -> Run:
    """Solve targets (M, n_ee, 3) one by one from x0 (cold) or from the previous solution (warm),
    ``passes`` times: the last pass's answers, the times as :meth:`Run.of_passes`."""
    lower, upper = robot.bounds
    X, times = np.empty((len(targets), robot.dof)), np.empty((passes, len(targets)))
    for r in range(passes):
        if isinstance(solve, Numbered):
            solve.reset()  # every pass the same rng per point
        x_start = x0
        for k, target in enumerate(targets):
            t0 = time.perf_counter()
            X[k] = solve(target, x_start)
            times[r, k] = time.perf_counter() - t0
            if warm:  # as track_path: a slightly infeasible solution must not make the next start invalid
                x_start = np.clip(X[k], lower, upper)
    return Run.of_passes(X, times)


def run_track_path(
    robot: coopik.CooperativeRobot, algorithm: str, tolerance: float, path: np.ndarray, repeats: int = 1
) -> Run:
    """``repeats`` calls of ``track_path`` on ``path``: the last call's answers, per point the median
    over the calls of ``result.time``, and the median call's wall time / M."""
    walls, times = [], []
    for _ in range(repeats):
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
        walls.append(time.perf_counter() - t0)
        times.append(np.asarray(res.time))
    return Run(np.asarray(res.x), np.median(times, axis=0), float(np.median(walls)) / len(path))


def path_targets(name: str, points: int) -> np.ndarray:
    """The path's first ``points`` targets of both end-effectors (M, n_ee, 3)."""
    master = coopik.paths.get(name)(PATH_POINTS)[:points]
    return master[:, None, :] + np.vstack([np.zeros((1, 3)), RELATIVE])[None]  # (M, n_ee, 3)


@dataclass
class Metrics:
    """What is reported of one solver on one workload."""

    times: np.ndarray
    wall_mean: float
    errors: np.ndarray  # (M, n_ee) [m]
    motion: np.ndarray  # (M,) ||x(k) - x(k-1)||, x(-1) = the start
    steps: np.ndarray  # (M-1,) max_j |x_j(k) - x_j(k-1)|, k >= 1
    violation: np.ndarray  # (M,) largest amount outside the bounds

    @staticmethod
    def of(robot: coopik.CooperativeRobot, run: Run, targets: np.ndarray, x0: np.ndarray) -> Metrics:
        """The metrics of ``run``, errors by coopik's FK."""
        lower, upper = robot.bounds
        errors = np.linalg.norm(robot.positions(run.X) - targets, axis=2)
        delta = np.diff(np.vstack([x0, run.X]), axis=0)
        violation = np.maximum(np.maximum(lower - run.X, run.X - upper).max(axis=1), 0.0)
        return Metrics(
            run.times, run.wall_mean, errors, np.linalg.norm(delta, axis=1), np.abs(delta[1:]).max(axis=1), violation
        )

    @staticmethod
    def pool(parts: list[Metrics]) -> Metrics:
        """The metrics of several workloads' points together (wall time weighted by points)."""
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

    def line(cells: list[str]) -> str:
        return "| " + " | ".join(c.rjust(w) if i else c.ljust(w) for i, (c, w) in enumerate(zip(cells, widths))) + " |"

    print(line(head))
    print("|" + "|".join(("-" * (w + 1) + ":") if i else ("-" * (w + 2)) for i, w in enumerate(widths)) + "|")
    for r in rows:
        print(line(r))
    print()


def ms(t: float) -> str:
    """Seconds as milliseconds, three decimals."""
    return f"{t * 1e3:.3f}"


def versions() -> str:
    """The versions of coopik and the in-process peers."""
    names = ["coopik", "numba", "pin", "pytracik", "pin-pink", "daqp", "qpsolvers"]
    out = []
    for n in names:
        try:
            out.append(f"{n} {importlib.metadata.version(n)}")
        except importlib.metadata.PackageNotFoundError:
            out.append(f"{n} (not installed)")
    return ", ".join(out)


def load() -> str:
    """The load averages (1, 5, 15 min)."""
    return ", ".join(f"{v:.2f}" for v in os.getloadavg())


def motion_after_first(parts: dict[str, Metrics]) -> float:
    """Mean motion over every path point but each path's first (the jump from x0)."""
    return float(np.concatenate([m.motion[1:] for m in parts.values()]).mean())


def print_paths(
    pooled: dict[str, Metrics], per_path: dict[str, dict[str, Metrics]], ref: str | None, points: int, repeats: int
) -> None:
    """Workload 1's tables."""
    print(f"## Workload 1: the four paper paths, {points} points each, warm-started from the previous solution\n")
    ref_t = float(np.median(pooled[ref].times)) if ref else None
    head = [
        "solver",
        "wall per point [ms]",
        "median [ms]",
        "p95 [ms]",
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
                ms(m.wall_mean),
                ms(med),
                ms(float(np.percentile(m.times, 95))),
                f"{np.sqrt(np.mean(m.errors**2)):.1e}",
                f"{m.errors.max():.1e}",
                f"{m.motion.mean():.4f}",
                f"{m.steps.max():.4f}",
                f"{m.violation.max():.1e}",
                f"{med / ref_t:.3g}" if ref_t else "-",
            ]
        )
    table(head, rows)
    print(f"wall per point: the median of {repeats} passes over each path of the pass's wall time / M; for the")
    print("track_path rows the whole call's, for the others the sum of the per-point wall times (one solve")
    print("including the Python call; PlaCo and mink measured in their own process). median/p95: over the")
    print("points of each point's median time; for the track_path rows of result.time, the solver's own")
    print("time per point inside the call.")
    print("RMS / max error over all points and both end-effectors, by coopik's FK; motion = ||x(k) - x(k-1)||")
    print(f"with x(-1) = x0; ratios: median time / median of {ref or '(no coopik run)'}.\n")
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


def print_subprocess_peers(peers: list[SubprocessPeer], pooled: dict[str, Metrics], cold: dict[str, Metrics]) -> None:
    """How far PlaCo and mink got, in how many iterations: do they reach their tolerance?"""
    ran = [p for p in peers if p.runs]
    if not ran:
        return
    print("## PlaCo and mink: their own stop (both errors within the tolerance, or 100 iterations)\n")
    rows = []
    for peer in ran:
        for label, metrics, names, tol in (
            ("paths", pooled.get(peer.name), [f"path {p}" for p in PATHS], PRECISE),
            ("cold", cold.get(peer.name), ["cold"], COLD_SUCCESS),
        ):
            if metrics is None:
                continue
            its = np.concatenate([peer.iterations[n] for n in names])
            worst = metrics.errors.max(axis=1)
            rows.append(
                [
                    f"{peer.name} {label}",
                    f"{tol:g}",
                    f"{int((worst <= tol).sum())}/{worst.size}",
                    f"{np.median(its):g}",
                    f"{its.max()}",
                    f"{int((its >= SUBPROCESS_MAX_ITERATIONS).sum())}",
                    f"{np.median(worst):.1e}",
                    f"{worst.max():.1e}",
                    ms(float(np.median(metrics.times))),
                    ms(float(metrics.times.mean())),
                ]
            )
    table(
        [
            "peer",
            "tolerance [m]",
            "within it (coopik's FK)",
            "median iterations",
            "max",
            "at the cap",
            "median error [m]",
            "max error [m]",
            "median [ms]",
            "mean [ms]",
        ],
        rows,
    )
    print("iterations: PlaCo's solver.solve(True) calls / mink's solve_ik steps per point; the time is to")
    print("the peer's own stop, the cap included.\n")


def print_cold(cold: dict[str, Metrics], ref: str | None, n: int) -> None:
    """Workload 2's table."""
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


def cold_successes(m: Metrics) -> int:
    """The targets solved within the success threshold, strictly inside the bounds."""
    return int(((m.errors.max(axis=1) <= COLD_SUCCESS) & (m.violation <= 0.0)).sum())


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
    share = cold_successes(cold_run) / cold_run.times.size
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


def print_issue18(
    pooled: dict[str, Metrics], cold: dict[str, Metrics], alg: str, placo: SubprocessPeer, repeats: int
) -> None:
    """PASS/MISS against issue 18's "done when": coopik's ``alg`` beside PlaCo."""
    track, bound, cold_run = (
        pooled.get(f"coopik {alg} track_path"),
        pooled.get(f"coopik {alg} Problem.solve"),
        cold.get(f"coopik {alg}"),
    )
    if track is None or bound is None or cold_run is None:
        return
    tol = TOLERANCE.get(alg, 1e-4)
    lines: list[tuple[str, str, str]] = []
    worst = max(track.errors.max(), bound.errors.max())
    lines.append(
        (
            "PASS" if worst <= 1e-9 else "MISS",
            f"warm paper paths at 1e-9 m ({track.times.size} points; track_path and Problem.solve, tolerance {tol:g} m)",
            f"max error {track.errors.max():.1e} m and {bound.errors.max():.1e} m",
        )
    )
    pl = pooled.get("PlaCo")
    why = f"PlaCo skipped: {placo.skipped}" if placo.skipped else "PlaCo did not run"
    if pl is None:
        lines.append(("SKIP", "track_path >= 5x faster per point than PlaCo", why))
        lines.append(("SKIP", "warm Problem.solve >= 3x faster than PlaCo's pair solve", why))
    else:
        ratio = pl.wall_mean / track.wall_mean
        lines.append(
            (
                "PASS" if ratio >= 5 else "MISS",
                "track_path >= 5x faster per point than PlaCo",
                f"{ratio:.2f}x: track_path {track.wall_mean * 1e3:.4f} ms per point (whole call / M) vs PlaCo "
                f"{pl.wall_mean * 1e3:.4f} ms (its pass / M), the median of {repeats} passes per path; PlaCo's "
                f"median point {np.median(pl.times) * 1e3:.4f} ms",
            )
        )
        bound_t, pl_t = float(np.median(bound.times)), float(np.median(pl.times))
        lines.append(
            (
                "PASS" if pl_t >= 3 * bound_t else "MISS",
                "warm Problem.solve >= 3x faster than PlaCo's pair solve",
                f"{pl_t / bound_t:.2f}x: median {bound_t * 1e3:.4f} ms vs PlaCo median {pl_t * 1e3:.4f} ms per point",
            )
        )
    n_ok, n = cold_successes(cold_run), cold_run.times.size
    lines.append(
        (
            "PASS" if n_ok == n else "MISS",
            f"cold targets stay {n}/{n}" + ("" if n == 1000 else " (the issue counts 1,000: this run has fewer)"),
            f"{n_ok}/{n} within {COLD_SUCCESS:g} m inside the bounds, median {np.median(cold_run.times) * 1e3:.3f} ms",
        )
    )
    print(f"## coopik {alg} against issue 18's figures (beside PlaCo)\n")
    for verdict, what, measured in lines:
        print(f"{verdict}  {what}: {measured}")
    print()


# ---- main ----------------------------------------------------------------------------------


def main(argv: list[str] | None = None) -> int:
    """Run the workloads and print the tables and the PASS/MISS lines."""
    argv = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--points", type=int, help="points per path (default 200, quick 20)")
    ap.add_argument("--cold", type=int, help="cold FK-sampled targets (default 1000, quick 50)")
    ap.add_argument("--quick", action="store_true", help="--points 20 --cold 50 --repeats 1")
    ap.add_argument(
        "--repeats", type=int, help="passes over each path per solver, the median timed (default 3, quick 1)"
    )
    ap.add_argument("--algorithms", nargs="+", default=["hybrid", "sde"], help="coopik algorithms (default hybrid sde)")
    ap.add_argument(
        "--peer-tol", type=float, default=1e-6, help="position tolerance of TRAC-IK and Pink [m] (default 1e-6)"
    )
    peers = subprocess_peers()
    for peer in peers:
        ap.add_argument(
            peer.option,
            metavar="PATH",
            help=f"the Python of {peer.name}'s venv (default ${peer.env}, else benchmarks/peers/{peer.venv}/bin/python;"
            " '' skips it)",
        )
    args = ap.parse_args(argv)
    points = args.points or (20 if args.quick else PATH_POINTS)
    n_cold = args.cold or (50 if args.quick else 1000)
    repeats = args.repeats or (1 if args.quick else 3)

    wall0 = time.perf_counter()
    print("# bench_peers: coopik beside TRAC-IK, Pink, PlaCo and mink, two youBots (D = 16)\n")
    for line in machine_lines(versions()):
        print(line)
    print()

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
            make_problem(robot, alg, tol)(first, X0)
        except coopik.CoopikError as err:
            print(f"note: coopik algorithm '{alg}' skipped ({err})")
            continue
        coopik_algs.append((alg, tol))
        adapters[f"coopik {alg} Problem.solve"] = make_problem(robot, alg, tol)
        adapters[f"coopik {alg} solve_ik"] = make_coopik(robot, alg, tol)
        try:
            run_track_path(robot, alg, tol, first[None, 0])
            tracked.append(alg)
        except coopik.CoopikError as err:
            print(f"note: coopik track_path with '{alg}' skipped ({err})")

    # the peers in their own venvs: both workloads in one process each, before anything else is timed
    targets_by_path = {path: path_targets(path, points) for path in PATHS}
    X_cold = robot.sample(n_cold, np.random.default_rng(COLD_SEED))
    cold_targets = robot.positions(X_cold)
    jobs: dict[str, worker_io.Job] = {
        f"path {p}": (t, X0, True, PRECISE, SUBPROCESS_MAX_ITERATIONS, repeats) for p, t in targets_by_path.items()
    }
    jobs["cold"] = (cold_targets, robot.middle, False, COLD_SUCCESS, SUBPROCESS_MAX_ITERATIONS, 1)
    for peer, given in zip(peers, (args.placo_python, args.mink_python)):
        peer.resolve(given)
        print(f"load avg: {load()} before {peer.name}")
        peer.run(robot, jobs)

    print(
        f"TRAC-IK : pytracik, Speed, timeout {tracik_default_timeout() * 1e3:g} ms (its default), "
        f"epsilon {args.peer_tol / np.sqrt(3):.2g} per twist component, free wrist (position only)"
    )
    print(
        f"Pink    : daqp, default limits, dt {PINK_DT:g} s, stop at {args.peer_tol:g} m or {PINK_MAX_ITERATIONS} iterations"
    )
    for peer in peers:
        if peer.runs:
            print(
                f"{peer.name:<8}: {peer.versions}; {peer.python}, own process ({peer.seconds:.1f} s); stop at "
                f"{PRECISE:g} m on the paths, {COLD_SUCCESS:g} m cold, or {SUBPROCESS_MAX_ITERATIONS} iterations"
            )
        else:
            print(f"{peer.name:<8}: skipped ({peer.skipped})")
    print(
        "coopik  : "
        + ", ".join(f"{a} (tolerance {t:g} m on the paths, {COLD_SUCCESS:g} m cold)" for a, t in coopik_algs)
        + f"; {repeats} pass(es) over each path per solver"
    )
    print()
    ref = f"coopik {coopik_algs[0][0]}" if coopik_algs else None

    # workload 1
    t0 = time.perf_counter()
    print(f"load avg: {load()} before workload 1\n")
    per_path: dict[str, dict[str, Metrics]] = {}
    for path, targets in targets_by_path.items():
        runs = {name: run_points(robot, solve, targets, X0, True, repeats) for name, solve in adapters.items()}
        for peer in peers:
            if peer.runs:
                runs[peer.name] = peer.runs[f"path {path}"]
        for alg, tol in coopik_algs:
            if alg in tracked:
                runs[f"coopik {alg} track_path"] = run_track_path(robot, alg, tol, targets[:, 0], repeats)
        for name, run in runs.items():
            per_path.setdefault(name, {})[path] = Metrics.of(robot, run, targets, X0)
    coopik_rows = [f"coopik {a} {how}" for a, _ in coopik_algs for how in ("track_path", "Problem.solve", "solve_ik")]
    order = (
        [n for n in adapters if not n.startswith("coopik")]
        + [p.name for p in peers if p.runs]
        + [n for n in coopik_rows if n in per_path]
    )
    per_path = {name: per_path[name] for name in order}
    pooled = {name: Metrics.pool(list(parts.values())) for name, parts in per_path.items()}
    print_paths(pooled, per_path, f"{ref} solve_ik" if ref else None, points, repeats)
    print(f"(workload 1 took {time.perf_counter() - t0:.0f} s)\n")

    # workload 2: the same adapters, coopik's aiming at the success threshold, rng = i for target i
    t0 = time.perf_counter()
    print(f"load avg: {load()} before workload 2\n")
    for alg, _ in coopik_algs:
        del adapters[f"coopik {alg} solve_ik"], adapters[f"coopik {alg} Problem.solve"]
        adapters[f"coopik {alg}"] = make_coopik(robot, alg, COLD_SUCCESS)
    cold_runs = {name: run_points(robot, solve, cold_targets, robot.middle, False) for name, solve in adapters.items()}
    for peer in peers:
        if peer.runs:
            cold_runs[peer.name] = peer.runs["cold"]
    cold_order = [n for n in adapters if not n.startswith("coopik")] + [p.name for p in peers if p.runs]
    cold_order += [n for n in cold_runs if n.startswith("coopik")]
    cold = {name: Metrics.of(robot, cold_runs[name], cold_targets, robot.middle) for name in cold_order}
    print_cold(cold, ref, n_cold)
    print(f"(workload 2 took {time.perf_counter() - t0:.0f} s)\n")

    print_subprocess_peers(peers, pooled, cold)
    if coopik_algs:
        print_targets(pooled, cold, coopik_algs[0][0])
        print_issue18(pooled, cold, coopik_algs[0][0], peers[0], repeats)

    print(f"load avg: {load()} at end; total {time.perf_counter() - wall0:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
