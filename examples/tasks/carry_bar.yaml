# A bar carried along the paper's sinusoidal path (path 1, 200 points) as a real cooperative
# carry is posed: the object's pose over time (turning with the path's tangent), a grasp fixed
# on the bar for each gripper, both grippers' approach axes along the bar (facing each other,
# turning with it), and no two collision objects closer than 0.02 m.
#
# task.object        the bar's path and yaw; grasps in the bar's frame [m], master first;
#                    shape: the bar as a collision body (0.6 m along its y axis, 3 cm square),
#                    kept from the bases and arms, not from the grippers holding it.
# task.orientation   frame: object: the directions are in the bar's frame and turn with it;
#                    the master's approach axis (tool z) along the bar's -y, towards the other
#                    grasp, the follower's along +y.
# task.collision     the least distance [m] every checked pair of collision objects keeps.
#
# Solved with hybrid (the default): 200 of 200 points within 1e-9 m and 1e-9 rad, least
# clearance 0.040 m. See docs/goals.md.

robot:
  model: youbots

task:
  initial:                       # x0 [m, rad]: the paper's part-1 start; joints not named stay neutral
    mm1_arm_joint_2: 1.5707963267948966
    mm1_arm_joint_3: -1.5707963267948966
    mm1_arm_joint_4: 1.5707963267948966
    mm2_base_y: -0.5
    mm2_arm_joint_2: 1.5707963267948966
    mm2_arm_joint_3: -1.5707963267948966
    mm2_arm_joint_4: 1.5707963267948966
  object:
    path: {type: sinusoidal, points: 200}
    yaw: tangent
    grasps: [[0.0, 0.25, 0.0], [0.0, -0.25, 0.0]]
    shape: {box: [0.03, 0.6, 0.03]}
  orientation:
    - {axis: z, direction: [0.0, -1.0, 0.0], frame: object}
    - {axis: z, direction: [0.0, 1.0, 0.0], frame: object}
  collision: {clearance: 0.02}

output:
  dir: ../../results/carry_bar
