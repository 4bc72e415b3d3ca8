# The two youBots carry a 0.5 m bar along the paper's rose path (path 4), the bar turning with
# the path: the task is the held object's pose, not the master's path.
#
# task.object.path    the bar's centre [m], any path type (here the paper's rose, 200 points)
# task.object.yaw     the bar's heading about the world z axis: "tangent" turns its x axis along
#                     the path; a number [rad] holds one heading; a list gives one per point
# task.object.grasps  each gripper's point on the bar, in the bar's frame [m], master first:
#                     the grippers hold its two ends, +-0.25 m on its y axis, so the bar stays
#                     across the direction of travel. Gripper k's target is p_obj + R_obj g_k.
# task.object.shape   the bar as a collision body: a box 0.6 m along its y axis (5 cm past each
#                     grasp), 3 cm square, kept 0.02 m from the bases and arms (not from the
#                     grippers that hold it nor their wrists; see docs/goals.md).
#
# Collision avoidance is on by default (the youBots have collision geometry): the bases no
# longer pass through each other where the rose turns.
#
# Solved with hybrid (the default) to 1e-9 m. `coopik track examples/tasks/rose_object.yaml`
# writes the results and animation.html, where the bar (purple) turns as it is carried.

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
    path: {type: rose, points: 200}
    yaw: tangent
    grasps: [[0.0, 0.25, 0.0], [0.0, -0.25, 0.0]]
    shape: {box: [0.03, 0.6, 0.03]}

output:
  dir: ../../results/rose_object
