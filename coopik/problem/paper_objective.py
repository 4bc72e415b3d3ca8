"""The cooperative IK objective of the paper (eqs. 11-18) over a whole population.

For targets ``p_1*`` (master) and ``p_k* = p_1* + relative_k`` and a population X (N, D):

    e_k(x)    = || p_k* - p_k(x) ||                      (eqs. 12-13)  [m]
    x_error   = || x - x_prev ||                          (eq. 14)      [mixed m, rad]
    f(x)      = alpha * sum_k e_k + beta * x_error        (eq. 15)
    P_l, P_u  = one-sided quadratic limit penalties       (eqs. 16-17)
    f'(x)     = f(x) + delta * (P_l + P_u)                (eq. 18)

The paper's relative vector d enters as ``relative = -d`` (p_2* = p_1* - d). Norms, not
squares: with alpha > beta the minimiser reaches e_k = 0 exactly and is the minimum-motion IK
solution (reconstruction.md section 3).

With the robot's compiled kinematics the whole evaluation is one compiled kernel
(:func:`evaluate_population`), registered with :mod:`coopik.optimizers` for the
:class:`CooperativeKernel` type, so the optimizers' compiled drivers call it without leaving
machine code. A robot on the Pinocchio backend is evaluated from ``robot.positions(X)`` by
:func:`evaluate_positions` on the Python driver; both paths share the formula (``_position_term``, ``_fprime``) and
the stop test (:func:`kernel_finished`).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields, replace
from typing import NamedTuple

import numpy as np
from numba import njit

from coopik.exceptions import SettingsError
from coopik.goals.positions import checked_vector as _vector
from coopik.goals.positions import relative_array
from coopik.model.kinematics import TreeArrays
from coopik.model.kinematics.compiled import LANES, block_buffers, block_placements, frame_position
from coopik.model.robot import CooperativeRobot
from coopik.optimizers.objective import register_objective

__all__ = [
    "ProblemSettings",
    "CooperativeIKProblem",
    "CooperativeKernel",
    "evaluate_population",
    "evaluate_positions",
    "stop_test",
    "kernel_finished",
    "STOP_RULES",
    "NORMS",
    "PAPER_TOLERANCE",
]

STOP_RULES = ("max", "sum", "fprime")
NORMS = ("norm", "squared")
PAPER_TOLERANCE = 1e-4  # the paper's s_stop [m]: the population algorithms' default tolerance


@dataclass(frozen=True)
class ProblemSettings:
    """Weights, tolerance and stop rule of the cooperative objective (paper defaults)."""

    alpha: float = 1.5  # weight of the position errors [1/m]
    beta: float = 0.6  # weight of the joint motion ||x - x_prev|| [1/(m or rad)]
    delta: float = 1000.0  # weight of the quadratic joint-limit penalty [1/(m or rad)^2]
    tolerance: float | None = (
        None  # position tolerance of every end-effector [m]; None: the solver's default (PAPER_TOLERANCE for the population algorithms)
    )
    orientation_tolerance: float | None = (
        None  # [rad] tolerance of every orientation target; None: the position tolerance's number
    )
    stop_rule: str = "max"  # "max": every e_k < tol (paper); "sum": sum e_k < tol; "fprime": f' < tol
    objective_norm: str = "norm"  # "norm" (paper) or "squared" (a known-wrong variant, kept for the test that shows it)
    strict_bounds: bool = True  # a solution counts as found only inside the bounds (off: the paper's rule)

    def __post_init__(self):
        for name in ("alpha", "beta", "delta", "tolerance", "orientation_tolerance"):
            value = getattr(self, name)
            if name in ("tolerance", "orientation_tolerance") and value is None:
                continue
            if isinstance(value, bool):  # a bool is an int to Python: `alpha: true` would become 1
                raise SettingsError(
                    f"objective setting '{name}' must be a finite number >= 0, got the boolean "
                    f"{value!r} (true/false is not a number)"
                )
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0:
                raise SettingsError(f"objective setting '{name}' must be a finite number >= 0, got {value!r}")
        if self.tolerance is not None and self.tolerance <= 0:
            raise SettingsError(
                f"objective setting 'tolerance' must be > 0 [m] (or None: the solver's default), got {self.tolerance!r}"
            )
        if self.orientation_tolerance is not None and self.orientation_tolerance <= 0:
            raise SettingsError(
                "objective setting 'orientation_tolerance' must be > 0 [rad] (or None: the position tolerance's "
                f"number), got {self.orientation_tolerance!r}"
            )
        if self.stop_rule not in STOP_RULES:
            raise SettingsError(
                f"objective setting 'stop_rule' must be one of {', '.join(STOP_RULES)}, got {self.stop_rule!r}"
            )
        if self.objective_norm not in NORMS:
            raise SettingsError(
                f"objective setting 'objective_norm' must be one of {', '.join(NORMS)}, got {self.objective_norm!r}"
            )
        if not isinstance(self.strict_bounds, bool):
            raise SettingsError(f"objective setting 'strict_bounds' must be true or false, got {self.strict_bounds!r}")

    def resolved(self, default: float) -> ProblemSettings:
        """A copy whose tolerance is ``default`` [m] where it is None (the solver's default).

        Raises:
            SettingsError: ``default`` is not a finite number > 0.
        """
        return replace(self, tolerance=default if self.tolerance is None else self.tolerance)

    @property
    def angle_tolerance(self) -> float:
        """[rad] the orientation targets' tolerance: ``orientation_tolerance``, else the position tolerance's number."""
        if self.orientation_tolerance is not None:
            return float(self.orientation_tolerance)
        return float(self.tolerance if self.tolerance is not None else PAPER_TOLERANCE)

    def to_dict(self) -> dict:
        """The settings as a plain dict (for summaries)."""
        return asdict(self)

    @classmethod
    def from_dict(cls, values: dict | None) -> ProblemSettings:
        """Settings from a plain dict (a task file's ``solver.objective``), rejecting unknown keys."""
        known = [f.name for f in fields(cls)]
        unknown = [k for k in (values or {}) if k not in known]
        if unknown:
            raise SettingsError(f"unknown objective setting(s) {', '.join(unknown)}; valid: {', '.join(known)}")
        return cls(**(values or {}))


class CooperativeKernel(NamedTuple):
    """What the compiled objective reads: one path point's objective and stop test, packed.

    Registered with :func:`coopik.optimizers.objective.register_objective`, so a problem whose
    ``kernel`` is one runs on the compiled drivers.
    """

    tree: TreeArrays | None  # the robot's kinematic tree (robot.tree_arrays); None: no compiled FK (Pinocchio backend)
    targets: np.ndarray  # (n_ee, 3) targets p_k* [m], the master's first
    x_prev: np.ndarray  # (D,) previous configuration [m or rad]
    lower: np.ndarray  # (D,) lower bounds [m or rad]
    upper: np.ndarray  # (D,) upper bounds [m or rad]
    alpha: float  # weight of the position errors [1/m]
    beta: float  # weight of the motion [1/(m or rad)]
    delta: float  # weight of the limit penalty [1/(m or rad)^2]
    squared: bool  # squares instead of norms (ProblemSettings.objective_norm == "squared")
    tolerance: float  # position tolerance of the stop test [m]
    rule: int  # stop rule, an index into STOP_RULES
    strict: bool  # the stop test also requires x inside the bounds


# Eqs. 12-18 are written once, in the two helpers below, whatever computed the positions:
# _position_term per end-effector, _fprime for the rest of the row.


@njit(cache=True, nogil=True)
def _position_term(targets, k, px, py, pz, squared):
    # e_k [m] of end-effector k at (px, py, pz) and its term in f: e_k, or e_k^2 if squared
    d2 = (targets[k, 0] - px) ** 2 + (targets[k, 1] - py) ** 2 + (targets[k, 2] - pz) ** 2
    e = math.sqrt(d2)
    return e, d2 if squared else e


@njit(cache=True, nogil=True)
def _fprime(X, n, position, kernel):
    # f'(x) of row n (eq. 18) given the sum of its position terms
    motion2 = 0.0
    penalty = 0.0
    x_prev, lower, upper = kernel.x_prev, kernel.lower, kernel.upper
    for j in range(X.shape[1]):
        v = X[n, j]
        motion2 += (v - x_prev[j]) ** 2
        if v <= lower[j]:
            penalty += (v - lower[j]) ** 2
        elif v >= upper[j]:
            penalty += (v - upper[j]) ** 2
    motion = motion2 if kernel.squared else math.sqrt(motion2)
    return kernel.alpha * position + kernel.beta * motion + kernel.delta * penalty


@njit(cache=True, nogil=True)
def evaluate_population(X, kernel, f_out, e_out):
    """f'(X) into ``f_out`` (N,) and e_k(X) into ``e_out`` (N, n_ee), FK by the kernel's tree."""
    ji, jf, fi, ff = kernel.tree
    N = X.shape[0]
    R, P, c, s = block_buffers(ji.shape[0])
    for n0 in range(0, N, LANES):
        count = min(LANES, N - n0)
        block_placements(X, n0, count, ji, jf, True, R, P, c, s)
        for lane in range(count):
            n = n0 + lane
            position = 0.0
            for k in range(fi.shape[0]):
                px, py, pz = frame_position(k, lane, fi, ff, R, P)
                e_out[n, k], term = _position_term(kernel.targets, k, px, py, pz, kernel.squared)
                position += term
            f_out[n] = _fprime(X, n, position, kernel)


@njit(cache=True, nogil=True)
def evaluate_positions(X, positions, kernel, f_out, e_out):
    """f'(X) and e_k(X) as :func:`evaluate_population`, from given positions (N, n_ee, 3) [m].

    The path of robots without compiled kinematics: the positions come from ``robot.positions``.
    """
    for n in range(X.shape[0]):
        position = 0.0
        for k in range(positions.shape[1]):
            p = positions[n, k]
            e_out[n, k], term = _position_term(kernel.targets, k, p[0], p[1], p[2], kernel.squared)
            position += term
        f_out[n] = _fprime(X, n, position, kernel)


@njit(cache=True, nogil=True)
def stop_test(best_x, best_f, best_e, lower, upper, tolerance, rule, strict):
    """The paper's stop test on the best individual (rule 0 max, 1 sum, 2 f'), optionally inside the bounds."""
    if rule == 0:
        met = True
        for k in range(best_e.shape[0]):
            if not best_e[k] < tolerance:
                met = False
    elif rule == 1:
        met = best_e.sum() < tolerance
    else:
        met = best_f < tolerance
    if met and strict:
        for j in range(best_x.shape[0]):
            if best_x[j] < lower[j] or best_x[j] > upper[j]:
                return False
    return met


@njit(cache=True, nogil=True)
def kernel_finished(best_x, best_f, best_e, kernel):
    """:func:`stop_test` with the tolerance, rule and bounds of ``kernel`` (the registered stop test)."""
    return stop_test(best_x, best_f, best_e, kernel.lower, kernel.upper, kernel.tolerance, kernel.rule, kernel.strict)


@njit(cache=True, nogil=True)
def _error_count(kernel):
    # one auxiliary value per end-effector: its position error e_k
    return kernel.targets.shape[0]


register_objective(CooperativeKernel, evaluate_population, kernel_finished, _error_count)


class CooperativeIKProblem:
    """f'(X) for one path point: the master target, the relative vectors and the previous x.

    Calling the problem on a population X (N, D) returns f'(X) (N,). With the robot's compiled
    kinematics, :attr:`kernel` is a registered :class:`CooperativeKernel`, so the compiled
    drivers of :mod:`coopik.optimizers` evaluate it without Python; without them (the
    Pinocchio backend) :attr:`kernel` is None and the Python driver runs, on positions from
    ``robot.positions``, with the same formula and stop test.
    """

    def __init__(
        self,
        robot: CooperativeRobot,
        target: np.ndarray,
        relative: np.ndarray,
        x_prev: np.ndarray,
        settings: ProblemSettings | None = None,
    ):
        """Set up the objective.

        Args:
            robot: the cooperative robot (compiled or Pinocchio kinematics).
            target: (3,) master end-effector target p_1* [m].
            relative: (n_ee - 1, 3) vectors p_k* - p_1* in the world frame [m].
            x_prev: (D,) previous configuration (x0 at the first path point).
            settings: weights, tolerance and stop rule; a tolerance of None becomes
                :data:`PAPER_TOLERANCE`.

        Raises:
            InputError: wrong shapes, non-finite values, or x_prev outside the bounds.
            SettingsError: settings that are not a :class:`ProblemSettings`.
        """
        self.robot = robot
        settings = settings if settings is not None else ProblemSettings()
        if not isinstance(settings, ProblemSettings):
            raise SettingsError(
                f"objective settings must be a ProblemSettings (see ProblemSettings.from_dict), got {type(settings).__name__}"
            )
        self.settings = settings.resolved(PAPER_TOLERANCE)
        self.target = _vector(target, (3,), "target")
        self.relative = relative_array(relative, robot.n_ee)
        self.x_prev = robot.check_configuration(x_prev, "x_prev")
        lower, upper = robot.bounds
        self.targets = np.ascontiguousarray(np.vstack([self.target, self.target + self.relative]))
        self.lower, self.upper = lower, upper
        s = self.settings
        self._data = CooperativeKernel(
            tree=robot.tree_arrays,
            targets=self.targets,
            x_prev=self.x_prev,
            lower=np.ascontiguousarray(lower),
            upper=np.ascontiguousarray(upper),
            alpha=float(s.alpha),
            beta=float(s.beta),
            delta=float(s.delta),
            squared=s.objective_norm == "squared",
            tolerance=float(s.tolerance),  # type: ignore[arg-type]  # resolved by the solver before a kernel is built
            rule=STOP_RULES.index(s.stop_rule),
            strict=bool(s.strict_bounds),
        )

    @property
    def kernel(self) -> CooperativeKernel | None:
        """The data of the compiled objective; None without compiled kinematics (then minimize runs the Python driver)."""
        return self._data if self._data.tree is not None else None

    @property
    def dof(self) -> int:
        """D."""
        return self.robot.dof

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """``(lower, upper)`` of the decision vector."""
        return self.lower.copy(), self.upper.copy()

    def evaluate(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """f'(X) (N,) and the position errors e_k (N, n_ee) [m]."""
        X = self.robot.check_population(X)
        f = np.empty(X.shape[0])
        e = np.empty((X.shape[0], self.robot.n_ee))
        if self._data.tree is not None:
            evaluate_population(X, self._data, f, e)
        else:
            evaluate_positions(X, self.robot.positions(X), self._data, f, e)
        return f, e

    def __call__(self, X: np.ndarray) -> np.ndarray:
        """f'(X) (N,) for X (N, D)."""
        return self.evaluate(X)[0]

    def errors(self, X: np.ndarray) -> np.ndarray:
        """Position errors e_k (N, n_ee) [m]."""
        return self.evaluate(X)[1]

    def motion(self, X: np.ndarray) -> np.ndarray:
        """||x - x_prev|| (N,)."""
        return np.linalg.norm(np.atleast_2d(X) - self.x_prev, axis=1)

    def finished(self, x_best: np.ndarray, f_best: float, e_best: np.ndarray) -> bool:
        """The stop test (the compiled drivers' :func:`kernel_finished`) on a point, its f' and errors [m]."""
        return bool(
            kernel_finished(
                np.asarray(x_best, dtype=np.float64), float(f_best), np.asarray(e_best, dtype=np.float64), self._data
            )
        )

    def is_solution(self, x: np.ndarray) -> bool:
        """Whether ``x`` meets the stop rule (and the bounds, with ``strict_bounds``)."""
        f, e = self.evaluate(x)
        return self.finished(x, f[0], e[0])
