# The two youBots carry a 0.5 m bar around the paper's circle (path 2), solved with coopik's
# default solver, hybrid: a compiled bounded Levenberg-Marquardt that reaches every target to
# machine precision (tolerance 1e-9 m by default) with the least joint motion from the previous
# point, and a global search (sde) for any point it cannot reach alone.
#
# The paper's own method on the same path is examples/tasks/circular.yaml (algorithm: sde).

robot:
  model: youbots                 # the two KUKA youBots shipped with coopik (mm1_ the master)

task:
  relative: [[0.0, -0.5, 0.0]]   # p2* - p1* in the world frame [m]
  initial:                       # x0 [m, rad]: the paper's part-1 start; joints not named stay neutral
    mm1_arm_joint_2: 1.5707963267948966
    mm1_arm_joint_3: -1.5707963267948966
    mm1_arm_joint_4: 1.5707963267948966
    mm2_base_y: -0.5
    mm2_arm_joint_2: 1.5707963267948966
    mm2_arm_joint_3: -1.5707963267948966
    mm2_arm_joint_4: 1.5707963267948966
  path: {type: circular, points: 200}

output:
  dir: ../../results/precise_circle
