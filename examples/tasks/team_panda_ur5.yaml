# A Franka panda and a UR5 (both from example-robot-data) on fixed bases 1.1 m apart, facing
# each other, carry a 0.2 m bar around a small circle between them. Both models' visual meshes
# are COLLADA files; the HTML animation draws them from simplified copies (coopik.viz.meshes).

robot:
  team:
    - {model: panda, prefix: pa_, pose: [0.0, 0.0, 0.0]}                       # x, y, theta [m, m, rad]
    - {model: ur5_robot, prefix: ur_, pose: [1.1, 0.0, 3.141592653589793]}
  end_effectors: [pa_panda_hand_tcp, ur_tool0]                              # the panda's hand is the master

task:
  relative: [[0.0, -0.2, 0.0]]   # p_ur5* - p_panda* in the world frame [m]
  initial:                       # x0 [rad]: both arms bent over the space between them
    pa_panda_joint2: 0.3
    pa_panda_joint4: -2.0
    pa_panda_joint6: 2.3
    ur_shoulder_lift_joint: -1.2
    ur_elbow_joint: 1.6
    ur_wrist_1_joint: -0.4
  path: {type: circular, points: 24, center: [0.55, 0.0], radius: 0.05, z: 0.25}
  # the UR's base and upper arm are closer than the clearance in each of 2000 random
  # configurations (CollisionModel.always_colliding): the model ships no SRDF that disables them
  collision:
    disabled: [[ur_base_link, ur_upper_arm_link]]

output:
  dir: ../../results/team_panda_ur5
