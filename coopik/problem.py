"""The cooperative IK objective of the paper (eqs. 11-18) over a whole population.

For targets ``p_1*`` (master) and ``p_k* = p_1* + relative_k`` and a population X (N, D):

    e_k(x)    = || p_k* - p_k(x) ||                      (eqs. 12-13)  [m]
    x_error   = || x - x_prev ||                          (eq. 14)      [mixed m, rad]
    f(x)      = alpha * sum_k e_k + beta * x_error        (eq. 15)
    P_l, P_u  = one-sided quadratic limit penalties       (eqs. 16-17)
    f'(x)     = f(x) + delta * (P_l + P_u)                (eq. 18)

The paper's relative vector d enters as ``relative = -d`` (p_2* = p_1* - d). Norms, not
squares: with alpha > beta the minimiser reaches e_k = 0 exactly and is the minimum-motion IK
solution (reconstruction.md section 3). The whole evaluation is one compiled kernel, so the
optimizers' compiled drivers call it without leaving machine code.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

import numpy as np
from numba import njit

from .exceptions import InputError, ModelError, SettingsError
from .kinematics.compiled import LANES, block_buffers, block_placements, frame_position
from .robot import CooperativeRobot

__all__ = ["ProblemSettings", "CooperativeIKProblem", "relative_array", "STOP_RULES", "NORMS"]

STOP_RULES = ("max", "sum", "fprime")
NORMS = ("norm", "squared")


@dataclass(frozen=True)
class ProblemSettings:
    """Weights, tolerance and stop rule of the cooperative objective (paper defaults)."""

    alpha: float = 1.5  # weight of the position errors [1/m]
    beta: float = 0.6  # weight of the joint motion ||x - x_prev|| [1/(m or rad)]
    delta: float = 1000.0  # weight of the quadratic joint-limit penalty [1/(m or rad)^2]
    tolerance: float = 1e-4  # position tolerance s_stop of every end-effector [m]
    stop_rule: str = "max"  # "max": every e_k < tol (paper); "sum": sum e_k < tol; "fprime": f' < tol
    objective_norm: str = "norm"  # "norm" (paper) or "squared" (a known-wrong variant, kept for the test that shows it)
    strict_bounds: bool = True  # a solution counts as found only inside the bounds (off: the paper's rule)

    def __post_init__(self):
        for name in ("alpha", "beta", "delta", "tolerance"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0:
                raise SettingsError(f"objective setting '{name}' must be a finite number >= 0, got {value!r}")
        if self.tolerance <= 0:
            raise SettingsError(f"objective setting 'tolerance' must be > 0 [m], got {self.tolerance!r}")
        if self.stop_rule not in STOP_RULES:
            raise SettingsError(f"objective setting 'stop_rule' must be one of {', '.join(STOP_RULES)}, got {self.stop_rule!r}")
        if self.objective_norm not in NORMS:
            raise SettingsError(f"objective setting 'objective_norm' must be one of {', '.join(NORMS)}, got {self.objective_norm!r}")
        if not isinstance(self.strict_bounds, bool):
            raise SettingsError(f"objective setting 'strict_bounds' must be true or false, got {self.strict_bounds!r}")

    def to_dict(self) -> dict:
        """The settings as a plain dict (for summaries)."""
        return asdict(self)

    @classmethod
    def from_dict(cls, values: dict | None) -> "ProblemSettings":
        """Settings from a plain dict (a task file's ``solver.objective``), rejecting unknown keys."""
        known = [f.name for f in fields(cls)]
        unknown = [k for k in (values or {}) if k not in known]
        if unknown:
            raise SettingsError(f"unknown objective setting(s) {', '.join(unknown)}; valid: {', '.join(known)}")
        return cls(**(values or {}))


@njit(cache=True, nogil=True)
def evaluate_population(X, prob, f_out, e_out):
    """f'(X) into ``f_out`` (N,) and e_k(X) into ``e_out`` (N, n_ee); ``prob`` from the problem."""
    ji, jf, fi, ff, targets, x_prev, lower, upper, alpha, beta, delta, squared = prob
    N, D = X.shape
    n_ee = fi.shape[0]
    R, P, c, s = block_buffers(ji.shape[0])
    for n0 in range(0, N, LANES):
        count = min(LANES, N - n0)
        block_placements(X, n0, count, ji, jf, True, R, P, c, s)
        for lane in range(count):
            n = n0 + lane
            position = 0.0
            for k in range(n_ee):
                px, py, pz = frame_position(k, lane, fi, ff, R, P)
                d2 = (targets[k, 0] - px) ** 2 + (targets[k, 1] - py) ** 2 + (targets[k, 2] - pz) ** 2
                e = math.sqrt(d2)
                e_out[n, k] = e
                position += d2 if squared else e
            motion2 = 0.0
            penalty = 0.0
            for j in range(D):
                v = X[n, j]
                motion2 += (v - x_prev[j]) ** 2
                if v <= lower[j]:
                    penalty += (v - lower[j]) ** 2
                elif v >= upper[j]:
                    penalty += (v - upper[j]) ** 2
            motion = motion2 if squared else math.sqrt(motion2)
            f_out[n] = alpha * position + beta * motion + delta * penalty


@njit(cache=True, nogil=True)
def problem_bounds(prob):
    """``(lower, upper, n_ee)`` of a problem's kernel tuple (kept beside its unpacking above)."""
    ji, jf, fi, ff, targets, x_prev, lower, upper, alpha, beta, delta, squared = prob
    return lower, upper, fi.shape[0]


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


def _vector(value, shape: tuple[int, ...], name: str) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be numbers of shape {shape}, got {value!r}") from None
    if arr.shape != shape:
        raise InputError(f"{name} must have shape {shape}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{name} has NaN or infinite entries: {arr.tolist()}")
    return np.ascontiguousarray(arr)


def relative_array(relative, n_ee: int) -> np.ndarray:
    """``relative`` as an (n_ee - 1, 3) array [m]; a flat vector of 3 (n_ee - 1) numbers is accepted."""
    try:
        arr = np.asarray(relative, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"relative must be numbers of shape ({n_ee - 1}, 3), got {relative!r}") from None
    if arr.ndim == 1 and arr.size == 3 * (n_ee - 1):
        arr = arr.reshape(n_ee - 1, 3)
    return _vector(arr, (n_ee - 1, 3), "relative (one row p_k* - p_1* per non-master end-effector)")


class CooperativeIKProblem:
    """f'(X) for one path point: the master target, the relative vectors and the previous x.

    Calling the problem on a population X (N, D) returns f'(X) (N,); the compiled drivers of
    :mod:`coopik.optimizers` use :attr:`kernel_args` to evaluate it without Python.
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
            robot: the cooperative robot (its compiled kinematics is required).
            target: (3,) master end-effector target p_1* [m].
            relative: (n_ee - 1, 3) vectors p_k* - p_1* in the world frame [m].
            x_prev: (D,) previous configuration (x0 at the first path point).
            settings: weights, tolerance and stop rule.

        Raises:
            InputError: wrong shapes, non-finite values, or x_prev outside the bounds.
        """
        self.robot = robot
        self.settings = settings if settings is not None else ProblemSettings()
        if not isinstance(self.settings, ProblemSettings):
            raise SettingsError(f"objective settings must be a ProblemSettings (see ProblemSettings.from_dict), got {type(self.settings).__name__}")
        self.target = _vector(target, (3,), "target")
        self.relative = relative_array(relative, robot.n_ee)
        self.x_prev = robot.check_configuration(x_prev, "x_prev")
        lower, upper = robot.bounds
        self.targets = np.ascontiguousarray(np.vstack([self.target, self.target + self.relative]))
        self.lower, self.upper = lower, upper
        if robot.tree is None:
            raise ModelError(
                "the cooperative objective runs on the compiled kinematics, which does not cover this model's "
                "joint types (see the warning at load time); revolute, continuous and prismatic joints are covered"
            )
        s = self.settings
        self.kernel_args = robot.tree.arrays() + (
            self.targets,
            self.x_prev,
            np.ascontiguousarray(lower),
            np.ascontiguousarray(upper),
            float(s.alpha),
            float(s.beta),
            float(s.delta),
            s.objective_norm == "squared",
        )
        self.stop_args = (float(s.tolerance), STOP_RULES.index(s.stop_rule), bool(s.strict_bounds))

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
        evaluate_population(X, self.kernel_args, f, e)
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

    def is_solution(self, x: np.ndarray) -> bool:
        """Whether ``x`` meets the stop rule (and the bounds, with ``strict_bounds``)."""
        f, e = self.evaluate(x)
        return bool(stop_test(np.asarray(x, dtype=float), f[0], e[0], self.lower, self.upper, *self.stop_args))
