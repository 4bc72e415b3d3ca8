"""Robot models: URDF/xacro to Pinocchio, teams, the decision vector, kinematics and collision."""
