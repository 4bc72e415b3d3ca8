# Three youBots (K = 3) composed in the task file, each from the project's single youBot
# model: the master mm1_ in the middle of a 1 m bar, mm2_ and mm3_ at its ends, around the
# paper's circle, with hybrid (the default solver).

robot:
  team:
    - {model: youbot, prefix: mm1_, pose: [0.0, 0.0, 0.0]}     # x, y, theta of the robot's root in the world [m, m, rad]
    - {model: youbot, prefix: mm2_, pose: [0.0, -0.5, 0.0]}
    - {model: youbot, prefix: mm3_, pose: [0.0, 0.5, 0.0]}
  end_effectors: [mm1_tool, mm2_tool, mm3_tool]

task:
  relative: [[0.0, -0.5, 0.0], [0.0, 0.5, 0.0]]   # p_k* - p1* [m]
  initial:                                         # the paper's part-1 arm pose for all three [rad]
    mm1_arm_joint_2: 1.5707963267948966
    mm1_arm_joint_3: -1.5707963267948966
    mm1_arm_joint_4: 1.5707963267948966
    mm2_arm_joint_2: 1.5707963267948966
    mm2_arm_joint_3: -1.5707963267948966
    mm2_arm_joint_4: 1.5707963267948966
    mm3_arm_joint_2: 1.5707963267948966
    mm3_arm_joint_3: -1.5707963267948966
    mm3_arm_joint_4: 1.5707963267948966
  path: {type: circular, points: 200}

output:
  dir: ../../results/three_youbots
