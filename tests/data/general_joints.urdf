<?xml version="1.0"?>
<robot name="general">
  <link name="base"/>
  <link name="l1"/><link name="l2"/><link name="l3"/><link name="l4"/><link name="l5"/><link name="l6"/>
  <link name="tip"/><link name="side"/>
  <joint name="r_unaligned" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0.05 -0.02 0.1" rpy="0.1 -0.2 0.3"/><axis xyz="0.6 0 0.8"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="p_unaligned" type="prismatic">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0 0.1 0.2" rpy="0.4 0 -0.5"/><axis xyz="0 0.6 -0.8"/>
    <limit lower="-0.3" upper="0.4" effort="1" velocity="1"/>
  </joint>
  <joint name="r_negative_z" type="revolute">
    <parent link="l2"/><child link="l3"/>
    <origin xyz="0.2 0 0" rpy="0 0.7 0"/><axis xyz="0 0 -1"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="r_x" type="revolute">
    <parent link="l3"/><child link="l4"/>
    <origin xyz="0 0 0.15" rpy="0.3 0.2 0.1"/><axis xyz="1 0 0"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="r_y" type="revolute">
    <parent link="l4"/><child link="l5"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="p_y" type="prismatic">
    <parent link="l5"/><child link="l6"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.2" upper="0.2" effort="1" velocity="1"/>
  </joint>
  <joint name="tip_mount" type="fixed">
    <parent link="l6"/><child link="tip"/>
    <origin xyz="0.1 0.05 0.02" rpy="0.5 0.6 0.7"/>
  </joint>
  <joint name="side_mount" type="fixed">
    <parent link="l3"/><child link="side"/>
    <origin xyz="0 0.2 0" rpy="0 0 1.0"/>
  </joint>
</robot>
