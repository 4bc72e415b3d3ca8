"""The paper's set-up and published results, in one place (reconstruction §5 and §7).

Everything the study, the report, the examples, the tests and the benchmarks take from
Kelemen et al. (PeerJ CS 419) lives here: the initial configurations of both parts, the relative
vector between the end-effectors, the four paths, the algorithms of Table 2, and the published
RMS errors, motion errors and times. Generic modules never import this one.
"""

from __future__ import annotations

import math

import numpy as np

from coopik.problem.paper_objective import PAPER_TOLERANCE

__all__ = [
    "ALGORITHMS",
    "PATHS",
    "PART1_X0",
    "PART2_X0",
    "RELATIVE",
    "TOLERANCE",
    "TABLE2",
    "MOTION",
    "TIME",
    "x0",
]

# Column order of Table 2 (the paper's method and its three baselines).
ALGORITHMS: tuple[str, ...] = ("cfpso", "fpa", "sde", "kabc")
# Row order of Table 2 (the figure captions number the trajectories 1-4 in this order).
PATHS: tuple[str, ...] = ("sinusoidal", "circular", "trapezoidal", "rose")

_H = math.pi / 2
_Q = math.pi / 4
# Reconstruction §5.4 (PROPOSED): the paper's x0 vectors are lost. Layout per robot:
# [x_b, y_b, θ_b, θ1..θ5]; MM2 stands 0.5 m to the -y side so that p2 = p1 + RELATIVE at x0.
PART1_X0: np.ndarray = np.array([0, 0, 0, 0, _H, -_H, _H, 0] + [0, -0.5, 0, 0, _H, -_H, _H, 0], dtype=float)
PART2_X0: np.ndarray = np.array([0, 0, 0, 0, _Q, _Q, _Q, 0] + [0, -0.5, 0, 0, _Q, _Q, _Q, 0], dtype=float)
PART1_X0.flags.writeable = False
PART2_X0.flags.writeable = False

# p2* - p1* in the world frame [m] (reconstruction §5.3: d = (0, 0.5, 0) with p2* = p1* - d).
RELATIVE: np.ndarray = np.array([[0.0, -0.5, 0.0]])
RELATIVE.flags.writeable = False

TOLERANCE = PAPER_TOLERANCE  # the paper's s_stop [m]

# Table 2: RMS position error (e1, e2) [m] over the 200 points (reconstruction §7.1).
TABLE2: dict[str, dict[str, tuple[float, float]]] = {
    "sinusoidal": {
        "cfpso": (4.9927e-2, 4.8456e-2),
        "fpa": (7.6444e-3, 7.3751e-3),
        "sde": (6.8059e-5, 6.8210e-5),
        "kabc": (5.2494e-3, 3.5065e-3),
    },
    "circular": {
        "cfpso": (4.6660e-2, 5.4808e-2),
        "fpa": (9.2997e-3, 9.5702e-3),
        "sde": (6.3131e-5, 6.3632e-5),
        "kabc": (3.2665e-3, 2.1096e-3),
    },
    "trapezoidal": {
        "cfpso": (4.9342e-2, 4.3967e-2),
        "fpa": (8.2215e-3, 8.9793e-3),
        "sde": (6.7407e-5, 6.4637e-5),
        "kabc": (3.9660e-3, 7.6678e-3),
    },
    "rose": {
        "cfpso": (4.8983e-2, 3.9981e-2),
        "fpa": (7.5944e-3, 8.0709e-3),
        "sde": (6.6192e-5, 6.5240e-5),
        "kabc": (2.5669e-3, 2.0876e-3),
    },
}

# Mean motion error ||x(k) - x(k-1)|| over all trajectories (reconstruction §7.2). The paper's
# SDE value contradicts its own text (see there): it is reported, not used as a check.
MOTION: dict[str, float] = {"cfpso": 1.6296, "fpa": 0.0959, "sde": 0.1033, "kabc": 0.0142}

# Mean execution time per IK solve [s] on an Intel i7-4770 (reconstruction §7.3).
TIME: dict[str, float] = {"cfpso": 4.9043, "fpa": 4.4768, "sde": 1.5828, "kabc": 3.2938}


def x0(part: int = 1) -> np.ndarray:
    """A writable copy of the initial configuration of the study's ``part`` (1 or 2)."""
    if part not in (1, 2):
        raise ValueError(f"the paper's study has parts 1 and 2, not {part!r}")
    return (PART1_X0 if part == 1 else PART2_X0).copy()
