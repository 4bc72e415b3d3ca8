# The paper's circular path (path 2, 200 points) with the grippers only 0.25 m apart, half the
# paper's 0.5 m, and collision avoidance on: no two collision objects of the pair (links of
# one youBot, or of the two) may come closer than 0.02 m.
#
# task.relative      p2* - p1* = [0, -0.25, 0] m: the paper's direction, shortened.
# task.collision     clearance [m], the least distance every checked pair keeps (default 0.02);
#                    `collision: true` takes the defaults. The pairs the shipped SRDF
#                    (urdf/coop_youbots.srdf) disables, and links of one robot that are always
#                    that close, are not checked; add more with
#                    `disabled: [[link_a, link_b], ...]`, or name another SRDF with `srdf:`
#                    (relative to this file).
#
# Solved with hybrid (the default). `coopik track examples/tasks/circle_collision.yaml` writes
# the results; metrics.csv has the clearance [m] of every point. See docs/goals.md.

robot:
  model: youbots

task:
  relative: [[0.0, -0.25, 0.0]]
  initial:                       # x0 [m, rad]: the paper's part-1 start; joints not named stay neutral
    mm1_arm_joint_2: 1.5707963267948966
    mm1_arm_joint_3: -1.5707963267948966
    mm1_arm_joint_4: 1.5707963267948966
    mm2_base_y: -0.5
    mm2_arm_joint_2: 1.5707963267948966
    mm2_arm_joint_3: -1.5707963267948966
    mm2_arm_joint_4: 1.5707963267948966
  path: {type: circular, points: 200}
  collision: {clearance: 0.02}

solver:
  algorithm: hybrid

output:
  dir: ../../results/circle_collision
