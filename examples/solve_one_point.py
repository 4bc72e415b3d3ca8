"""Solve the cooperative IK of one point: the master gripper at a target, the second 0.5 m beside it."""

import numpy as np

import coopik

robot = coopik.CooperativeRobot.youbots()
target = np.array([0.6, 0.1, 0.35])  # master end-effector target p1* [m]
relative = [[0.0, -0.5, 0.0]]  # p2* - p1* [m]

sol = coopik.solve_ik(robot, target, relative, x_prev=robot.middle, rng=0)
print(f"found: {sol.found} by the {sol.phase} phase of hybrid (the default solver), {sol.time * 1e3:.2f} ms")
print("errors [m]:", dict(zip(robot.end_effectors, sol.errors.round(6))))
for name, value in zip(robot.joint_names, sol.x):
    print(f"  {name:<16} {value: .4f}")
