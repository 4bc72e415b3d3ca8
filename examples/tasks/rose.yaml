# Paper path 4, rose: the master gripper (mm1_tool) follows
#   phi = 2 pi s, r = 0.2 cos(2 phi), t(k) = [0.6 + r cos(phi), r sin(phi), 0.35] m; four petals,
#   through the centre 4 times; length 1.94 m.
# Setup of Hernandez-Barragan et al. (2021) as reconstructed from the paper (docs/reconstruction.md §5.3-5.6).
#
# robot.model        "youbots" = the two KUKA youBots shipped with coopik (mm1_ the master, mm2_);
#                    a .urdf/.xacro path relative to this file or an example-robot-data name also work.
# robot.end_effectors  frame names, master first (the youbots default is [mm1_tool, mm2_tool]).
# task.relative      p2* - p1* in the world frame [m]: the paper's d = [0, 0.5, 0] with p2* = p1* - d,
#                    so MM2's gripper stays 0.5 m to the -y side of MM1's.
# task.initial       x0, part 1 of §5.4: x01 = [0, 0, 0, 0, pi/2, -pi/2, pi/2, 0],
#                    x02 = [0, -0.5, 0, 0, pi/2, -pi/2, pi/2, 0]  ([x, y, theta, q1..q5] per robot,
#                    [m] for x, y and [rad] for angles); joints left out would take the neutral value.
# task.path          the reference path; points = M, the number of IK solves along it.
# solver             the algorithm (coopik.algorithms(); the paper's sde here), the seed, its settings
#                    and objective weights; the values written here are the paper's (§5.6).
# output.dir         results folder, relative to this file (results/rose at the repository root).

robot:
  model: youbots
  end_effectors: [mm1_tool, mm2_tool]

task:
  relative: [[0.0, -0.5, 0.0]]
  initial:
    mm1_base_x: 0.0
    mm1_base_y: 0.0
    mm1_base_theta: 0.0
    mm1_arm_joint_1: 0.0
    mm1_arm_joint_2: 1.5707963267948966
    mm1_arm_joint_3: -1.5707963267948966
    mm1_arm_joint_4: 1.5707963267948966
    mm1_arm_joint_5: 0.0
    mm2_base_x: 0.0
    mm2_base_y: -0.5
    mm2_base_theta: 0.0
    mm2_arm_joint_1: 0.0
    mm2_arm_joint_2: 1.5707963267948966
    mm2_arm_joint_3: -1.5707963267948966
    mm2_arm_joint_4: 1.5707963267948966
    mm2_arm_joint_5: 0.0
  path:
    type: rose
    points: 200
  collision: false       # the paper's set-up: no collision avoidance (on by default for models with collision geometry)

solver:
  algorithm: sde
  seed: 1
  settings:
    population: 30         # N
    max_generations: 1000  # Gmax
    F: 0.5
    CR: 0.8
  objective:
    alpha: 1.5             # weight of the position errors
    beta: 0.6              # weight of the joint motion ("gamma" in the paper's text)
    delta: 1000.0          # weight of the joint-limit penalty
    tolerance: 1.0e-4      # s_stop [m]

output:
  dir: ../../results/rose
