# A bar carried once around the paper's circle, both grippers' approach axes along it: the bar
# turns a full revolution with the path's tangent, so the bases must turn with it. The paper's
# model bounds each base heading to [-pi, pi]; point-by-point tracking from x0 runs a heading into
# its bound and would jump, and the multistart planner (the default) finds a first point from
# which the whole turn is one continuous motion (the arm's first joint takes its share).
#
# task.object        the bar's path (the circle) and yaw (its tangent); grasps in the bar's frame [m].
# task.orientation   frame: object: the approach axes along the bar, facing each other.
# task.max_step      the largest step between points [rad, m]: a larger one is a jump (not found).
#
# Solved with hybrid (the default): 200 of 200 points within 1e-9 m and 1e-9 rad, no jump.

robot:
  model: youbots

task:
  initial:
    mm1_arm_joint_2: 1.5707963267948966
    mm1_arm_joint_3: -1.5707963267948966
    mm1_arm_joint_4: 1.5707963267948966
    mm2_base_y: -0.5
    mm2_arm_joint_2: 1.5707963267948966
    mm2_arm_joint_3: -1.5707963267948966
    mm2_arm_joint_4: 1.5707963267948966
  object:
    path: {type: circular, points: 200}
    yaw: tangent
    grasps: [[0.0, 0.25, 0.0], [0.0, -0.25, 0.0]]
  orientation:
    - {axis: z, direction: [0.0, -1.0, 0.0], frame: object}
    - {axis: z, direction: [0.0, 1.0, 0.0], frame: object}
  max_step: {angle: 0.2, length: 0.2}

output:
  dir: ../../results/carry_bar_circle
