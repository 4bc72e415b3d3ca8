"""Helpers of the coopik.report tests: a stand-in tracking result of the youBot pair."""

from __future__ import annotations

import types

import numpy as np

JOINTS = [
    f"mm{r}_{j}" for r in (1, 2) for j in ("base_x", "base_y", "base_theta", *(f"arm_joint_{i}" for i in range(1, 6)))
]


def fake_result(m: int = 20, rms: float = 1e-4, algorithm: str = "sde", seed: int = 0) -> types.SimpleNamespace:
    """A stand-in tracking result whose position errors have exactly the RMS ``rms`` for both arms."""
    rng = np.random.default_rng(seed)
    s = np.linspace(0.0, 1.0, m)
    path = np.stack([0.3 + 0.6 * s, 0.15 * np.sin(4 * np.pi * s), np.full(m, 0.35)], axis=1)
    relative = np.array([[0.0, -0.5, 0.0]])
    targets = np.concatenate([path[:, None], path[:, None] + relative[None]], axis=1)
    errors = np.full((m, 2), rms)
    x = np.cumsum(rng.normal(0.0, 0.01, (m, 16)), axis=0)
    return types.SimpleNamespace(
        algorithm=algorithm,
        seed=seed,
        path=path,
        relative=relative,
        targets=targets,
        positions=targets + rng.normal(0.0, rms / 2, targets.shape),
        errors=errors,
        x=x,
        motion=np.abs(rng.normal(0.01, 0.002, m)),
        time=np.abs(rng.normal(0.02, 0.002, m)),
        generations=np.full(m, 400),
        found=np.ones(m, dtype=bool),
        tolerance=1e-4,
        joint_names=list(JOINTS),
        end_effectors=["mm1_tool", "mm2_tool"],
    )
