<?xml version="1.0"?>
<!-- A planar two-link arm (links of 1 m, joints about world z) whose shoulder can turn through
     all but a 0.2 rad gap around angle 0: [0.1, 2 pi - 0.1]. Used by tests/test_solvers.py to
     build a joint-limit local minimum: from a shoulder angle just above the gap, a target just
     below it lies on the other side of the shoulder's lower limit. -->
<robot name="planar_limited_arm">
  <link name="base"/>
  <link name="upper"/>
  <link name="fore"/>
  <link name="tip"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="0.1" upper="6.183185307179586" effort="1" velocity="1"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="fore"/>
    <origin xyz="1 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="1" velocity="1"/>
  </joint>
  <joint name="tip_mount" type="fixed">
    <parent link="fore"/><child link="tip"/>
    <origin xyz="1 0 0" rpy="0 0 0"/>
  </joint>
</robot>
