# Two mobile manipulators whose bases are each one planar URDF joint (world x, y, theta of the
# base, unbounded unless bounded here: the default solver needs no bounds for them), carrying
# 3-joint arms, hold a 0.5 m bar around the paper's circle.
# floating_bases.yaml is the same with floating joints.

robot:
  model: ../models/planar_pair.urdf.xacro
  end_effectors: [r1_tool, r2_tool]
  xacro_args: {base_type: planar}

task:
  relative: [[0.0, -0.5, 0.0]]   # p2* - p1* [m]
  initial:                       # [m, rad]; joints not named stay at 0
    "r2_base:y": -0.5
    r1_shoulder: 0.3
    r1_elbow: 0.6
    r2_shoulder: 0.3
    r2_elbow: 0.6
  path: {type: circular, points: 200}

output:
  dir: ../../results/planar_bases
