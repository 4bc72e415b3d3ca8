# A youBot and a TIAGo with both arms, made mobile by a planar base, carry one bar together:
# the youBot's gripper at one end, TIAGo's two grippers at the other, around the paper's
# circle. Each robot comes from its own model (the project's youBot, example-robot-data's
# tiago_dual) and is placed in the world by its pose.

robot:
  team:
    - {model: youbot, prefix: mm1_, pose: [0.0, 0.0, 0.0]}                     # x, y, theta [m, m, rad]
    - {model: tiago_dual, prefix: tg_, base: planar, pose: [0.6, -1.2, 1.5707963267948966]}
  end_effectors: [mm1_tool, tg_arm_left_tool_link, tg_arm_right_tool_link]

task:
  # p_k* - p1* [m]: TIAGo's grippers 0.55 and 0.85 m to the -y side of the youBot's, 0.3 m apart
  relative: [[0.0, -0.55, 0.0], [0.0, -0.85, 0.0]]
  initial:
    mm1_arm_joint_2: 1.5707963267948966
    mm1_arm_joint_3: -1.5707963267948966
    mm1_arm_joint_4: 1.5707963267948966
  path: {type: circular, points: 200}

output:
  dir: ../../results/team_youbot_tiago
