"""Track the paper's circle (with hybrid, the default solver), save the run, and write a self-contained HTML animation."""

import numpy as np

import coopik
from coopik.viz import export_html

robot = coopik.CooperativeRobot.youbots()
# part-1 start of the paper's experiments: upper arms vertical, forearms forward
x0 = np.array([0, 0, 0, 0, np.pi / 2, -np.pi / 2, np.pi / 2, 0, 0, -0.5, 0, 0, np.pi / 2, -np.pi / 2, np.pi / 2, 0])

result = coopik.track_path(
    robot, coopik.paths.circular(200), [[0.0, -0.5, 0.0]], x0, rng=1, out="results/example_circle", overwrite=True
)
print("RMS error per end-effector [m]:", result.rms)
print("points within tolerance:", int(result.found.sum()), "of", result.n_points)
print("animation:", export_html(result, "results/example_circle/animation.html"))
