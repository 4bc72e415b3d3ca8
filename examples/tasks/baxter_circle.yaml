# Rethink's baxter (example-robot-data) holds a 0.75 m box between its grippers and carries it
# around a small circle in front of its chest: two 7-joint arms on a fixed torso, solved with
# the default hybrid solver. Its visual meshes are COLLADA files (26 MB of them); the HTML
# animation draws them from simplified copies (coopik.viz.meshes), a few megabytes in all.

robot:
  model: baxter
  end_effectors: [left_gripper, right_gripper]   # the left gripper is the master

task:
  relative: [[0.0, -0.75, 0.0]]  # p_right* - p_left* in the world frame [m]
  initial:                       # x0 [rad]: both arms bent forward, the grippers in front of the chest
    left_s0: -0.6
    left_s1: -0.55
    left_e1: 1.2
    left_w1: 0.9
    right_s0: 0.6
    right_s1: -0.55
    right_e1: 1.2
    right_w1: 0.9
  # 0.05 m around (0.72, 0.375), 0.05 m below the base frame (baxter's base is at its torso)
  path: {type: circular, points: 24, center: [0.72, 0.375], radius: 0.05, z: -0.05}
  # Baxter ships no SRDF: these pairs are closer than the clearance in each of 2000 random
  # configurations (CollisionModel.always_colliding), the torso's fitted box reaching the shoulders
  collision:
    disabled:
      - [torso, left_lower_shoulder]
      - [torso, left_upper_elbow]
      - [torso, right_lower_shoulder]
      - [torso, right_upper_elbow]

output:
  dir: ../../results/baxter_circle
