<?xml version="1.0"?>
<!-- Two mobile manipulators whose bases are each ONE URDF joint: planar (x, y, theta on the floor)
     or floating (x, y, z, roll, pitch, yaw), each carrying a 3-joint arm (yaw, shoulder, elbow).
     base_type: planar (default) or floating. -->
<robot name="planar_pair" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:arg name="base_type" default="planar"/>
  <xacro:property name="base_type" value="$(arg base_type)"/>

  <xacro:macro name="link_box" params="name size xyz color">
    <link name="${name}">
      <visual>
        <origin xyz="${xyz}"/>
        <geometry><box size="${size}"/></geometry>
        <material name="${color}"/>
      </visual>
    </link>
  </xacro:macro>

  <xacro:macro name="mobile_arm" params="prefix">
    <joint name="${prefix}base" type="${base_type}">
      <parent link="world"/>
      <child link="${prefix}base_link"/>
      <axis xyz="0 0 1"/>
    </joint>
    <xacro:link_box name="${prefix}base_link" size="0.5 0.35 0.12" xyz="0 0 0.06" color="grey"/>
    <joint name="${prefix}yaw" type="revolute">
      <parent link="${prefix}base_link"/>
      <child link="${prefix}shoulder_link"/>
      <origin xyz="0.15 0 0.12"/>
      <axis xyz="0 0 1"/>
      <limit lower="-2.9" upper="2.9" effort="10" velocity="1"/>
    </joint>
    <xacro:link_box name="${prefix}shoulder_link" size="0.08 0.08 0.2" xyz="0 0 0.1" color="orange"/>
    <joint name="${prefix}shoulder" type="revolute">
      <parent link="${prefix}shoulder_link"/>
      <child link="${prefix}upper_arm"/>
      <origin xyz="0 0 0.2"/>
      <axis xyz="0 1 0"/>
      <limit lower="-1.5" upper="1.5" effort="10" velocity="1"/>
    </joint>
    <xacro:link_box name="${prefix}upper_arm" size="0.3 0.06 0.06" xyz="0.15 0 0" color="orange"/>
    <joint name="${prefix}elbow" type="revolute">
      <parent link="${prefix}upper_arm"/>
      <child link="${prefix}forearm"/>
      <origin xyz="0.3 0 0"/>
      <axis xyz="0 1 0"/>
      <limit lower="-2.5" upper="2.5" effort="10" velocity="1"/>
    </joint>
    <xacro:link_box name="${prefix}forearm" size="0.25 0.05 0.05" xyz="0.125 0 0" color="orange"/>
    <joint name="${prefix}tool_joint" type="fixed">
      <parent link="${prefix}forearm"/>
      <child link="${prefix}tool"/>
      <origin xyz="0.25 0 0"/>
    </joint>
    <link name="${prefix}tool"/>
  </xacro:macro>

  <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
  <material name="orange"><color rgba="1.0 0.5 0.1 1"/></material>
  <link name="world"/>
  <xacro:mobile_arm prefix="r1_"/>
  <xacro:mobile_arm prefix="r2_"/>
</robot>
