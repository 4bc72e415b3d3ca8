"""Run every solver (coopik.algorithms()) on the same 20 points of the rose path: accuracy, motion and time."""

import numpy as np

import coopik

robot = coopik.CooperativeRobot.youbots()
x0 = np.array([0, 0, 0, 0, np.pi / 2, -np.pi / 2, np.pi / 2, 0, 0, -0.5, 0, 0, np.pi / 2, -np.pi / 2, np.pi / 2, 0])
path = coopik.paths.rose(200)[:20]

print(f"{'algorithm':<10} {'RMS e1 [m]':>11} {'RMS e2 [m]':>11} {'found':>6} {'motion':>8} {'median [ms]':>12}")
for name in coopik.algorithms():
    res = coopik.track_path(robot, path, [[0.0, -0.5, 0.0]], x0, algorithm=name, rng=1, progress=False, collision=False)
    e1, e2 = res.rms
    print(
        f"{name:<10} {e1:>11.2e} {e2:>11.2e} {int(res.found.sum()):>3}/{res.n_points} {res.motion[1:].mean():>8.4f} "
        f"{np.median(res.time) * 1e3:>12.3f}"
    )
