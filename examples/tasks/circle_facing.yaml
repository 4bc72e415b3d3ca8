# The paper's circular path (path 2, 200 points) with both grippers facing each other, as when
# the pair carries a box between its grippers: each gripper's approach axis (the youBot tool
# frame's z axis) is held horizontal and points at the other gripper.
#
# task.relative      p2* - p1* = [0, -0.5, 0] m, the paper's (gripper 2 on the -y side of gripper 1).
# task.orientation   one target per end-effector, master first: the tool axis `axis` along the
#                    unit `direction` in `frame` (world here; object only with task.object).
#                    The master's z points along the relative vector, [0, -1, 0]; the
#                    follower's along its opposite, [0, 1, 0]. A 5-DOF arm alone can point one
#                    axis while it places the gripper; with its mobile base the youBot can
#                    also reach a full `rotation: [[...], [...], [...]]`.
#
# Solved with hybrid (the default). `coopik track examples/tasks/circle_facing.yaml` writes the
# results; metrics.csv has orientation_error_mm1_tool and orientation_error_mm2_tool [rad].
# See docs/goals.md.

robot:
  model: youbots

task:
  relative: [[0.0, -0.5, 0.0]]
  initial:                       # x0 [m, rad]: the paper's part-1 start; joints not named stay neutral
    mm1_arm_joint_2: 1.5707963267948966
    mm1_arm_joint_3: -1.5707963267948966
    mm1_arm_joint_4: 1.5707963267948966
    mm2_base_y: -0.5
    mm2_arm_joint_2: 1.5707963267948966
    mm2_arm_joint_3: -1.5707963267948966
    mm2_arm_joint_4: 1.5707963267948966
  path: {type: circular, points: 200}
  orientation:
    - {axis: z, direction: [0.0, -1.0, 0.0], frame: world}   # mm1_tool: towards gripper 2
    - {axis: z, direction: [0.0, 1.0, 0.0], frame: world}    # mm2_tool: towards gripper 1

solver:
  algorithm: hybrid

output:
  dir: ../../results/circle_facing
