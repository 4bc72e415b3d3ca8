# A user path through a few waypoints, for the paper's two youBots.
#
# task.path.type     waypoints: a polyline through the listed [x, y, z] points [m], world frame.
# task.path.mode     arclength: resample at equal arc length along the polyline (the waypoints
#                    themselves are then generally not samples); linear: the same number of samples
#                    on every segment, whatever its length.
# task.path.points   the number of points M after resampling (leave it out to use the waypoints as is).
# task.relative      p2* - p1* [m]: MM2's gripper 0.5 m to the -y side of MM1's, as in the paper.
# task.initial       a mapping sets the named joints; the others take the neutral value (0).
# solver / output    as in the paper tasks; settings and objective left at their defaults.

robot:
  model: youbots

task:
  relative: [[0.0, -0.5, 0.0]]
  initial:
    mm1_arm_joint_2: 1.5707963267948966
    mm1_arm_joint_3: -1.5707963267948966
    mm1_arm_joint_4: 1.5707963267948966
    mm2_base_y: -0.5
    mm2_arm_joint_2: 1.5707963267948966
    mm2_arm_joint_3: -1.5707963267948966
    mm2_arm_joint_4: 1.5707963267948966
  path:
    type: waypoints
    mode: arclength
    points: 40
    waypoints:
      - [0.45, -0.15, 0.35]
      - [0.75, -0.15, 0.35]
      - [0.75, 0.15, 0.35]
      - [0.45, 0.15, 0.35]
      - [0.60, 0.00, 0.35]
  collision: false       # the paper's set-up: no collision avoidance (on by default for models with collision geometry)

solver:
  algorithm: sde
  seed: 1

output:
  dir: ../../results/waypoints
