# Two mobile manipulators whose bases are each one floating URDF joint (x, y, z, roll, pitch,
# yaw of the base; z, roll and pitch are held at zero by their bounds), carrying 3-joint arms,
# hold a 0.5 m bar around the paper's circle. planar_bases.yaml is the same with planar joints.

robot:
  model: ../models/planar_pair.urdf.xacro
  end_effectors: [r1_tool, r2_tool]
  xacro_args: {base_type: floating}
  bounds:                        # [m, rad]; x, y and yaw stay unbounded
    "r1_base:z": [0.0, 0.0]
    "r1_base:roll": [0.0, 0.0]
    "r1_base:pitch": [0.0, 0.0]
    "r2_base:z": [0.0, 0.0]
    "r2_base:roll": [0.0, 0.0]
    "r2_base:pitch": [0.0, 0.0]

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
  dir: ../../results/floating_bases
