# The bar of carry_bar_circle.yaml carried twice around the circle: it turns two revolutions. With
# the paper's base headings bounded to [-pi, pi] no continuous motion exists (a heading's range
# and the arm's first joint together turn the gripper by less than 4 pi), so this task exits 1
# and names the points and joints that would jump. With the headings unbounded
# (robot.xacro_args: {base_heading: continuous}) the same task is one continuous motion.
#
# task.max_step      the largest step between points [rad, m]: a larger one is a jump (not found).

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
    path: {type: circular, points: 400, turns: 2}
    yaw: tangent
    grasps: [[0.0, 0.25, 0.0], [0.0, -0.25, 0.0]]
  orientation:
    - {axis: z, direction: [0.0, -1.0, 0.0], frame: object}
    - {axis: z, direction: [0.0, 1.0, 0.0], frame: object}
  max_step: {angle: 0.2, length: 0.2}

output:
  dir: ../../results/carry_bar_circle_twice
