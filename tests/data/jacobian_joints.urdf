<?xml version="1.0"?>
<!-- A branched chain with every joint kind the compiled Jacobian covers, for tests/test_jacobian.py:
     unaligned prismatic and revolute axes, aligned prismatic and revolute axes under rotated
     placements, a continuous joint about z and an unaligned continuous joint, and a leaf
     revolute joint whose end-effector frame lies on its axis (a "spin" joint: it turns the
     frame without moving it). End-effectors: "tip" (end of the long branch), "side" (on a
     short branch off the middle of the chain) and "spin_tool" (on the spin joint).
     The continuous joints have no limits: give bounds for "c_z" and "c_unaligned". -->
<robot name="jacobian_joints">
  <link name="base"/>
  <link name="l1"/><link name="l2"/><link name="l3"/><link name="l4"/><link name="l5"/>
  <link name="l6"/><link name="l7"/><link name="l8"/>
  <link name="tip"/><link name="side"/><link name="spin_tool"/>
  <joint name="p_unaligned" type="prismatic">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0.05 -0.02 0.1" rpy="0.1 -0.2 0.3"/><axis xyz="0.6 0 0.8"/>
    <limit lower="-0.4" upper="0.5" effort="1" velocity="1"/>
  </joint>
  <joint name="r_unaligned" type="revolute">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0 0.1 0.2" rpy="0.4 0 -0.5"/><axis xyz="0.48 -0.6 0.64"/>
    <limit lower="-2.5" upper="2.5" effort="1" velocity="1"/>
  </joint>
  <joint name="c_z" type="continuous">
    <parent link="l2"/><child link="l3"/>
    <origin xyz="0.2 0 0.05" rpy="0 0.7 0"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="p_x" type="prismatic">
    <parent link="l3"/><child link="l4"/>
    <origin xyz="0 0.05 0.15" rpy="0.3 0.2 0.1"/><axis xyz="1 0 0"/>
    <limit lower="-0.2" upper="0.3" effort="1" velocity="1"/>
  </joint>
  <joint name="c_unaligned" type="continuous">
    <parent link="l4"/><child link="l5"/>
    <origin xyz="0.1 0 0.02" rpy="-0.6 0.1 0.9"/><axis xyz="0 0.8 -0.6"/>
  </joint>
  <joint name="r_x" type="revolute">
    <parent link="l5"/><child link="l6"/>
    <origin xyz="0.12 -0.03 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="tip_mount" type="fixed">
    <parent link="l6"/><child link="tip"/>
    <origin xyz="0.1 0.05 0.02" rpy="0.5 0.6 0.7"/>
  </joint>
  <joint name="r_side" type="revolute">
    <parent link="l3"/><child link="l7"/>
    <origin xyz="0 0.2 0" rpy="0 0 1.0"/><axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="1" velocity="1"/>
  </joint>
  <joint name="side_mount" type="fixed">
    <parent link="l7"/><child link="side"/>
    <origin xyz="0.15 0 -0.05" rpy="0.2 0 0"/>
  </joint>
  <joint name="r_spin" type="revolute">
    <parent link="l2"/><child link="l8"/>
    <origin xyz="0 -0.1 0.1" rpy="0.3 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="spin_mount" type="fixed">
    <parent link="l8"/><child link="spin_tool"/>
    <origin xyz="0 0 0.08" rpy="0 0.4 0"/>
  </joint>
</robot>
