<?xml version="1.0"?>
<!-- A one-joint slide with two declared xacro arguments, `prefix` here and `length` in the
     included two_args_length.xacro: tests/test_robot.py checks that a misspelt argument is
     an error listing both. -->
<robot name="two_args" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:arg name="prefix" default=""/>
  <xacro:include filename="two_args_length.xacro"/>
  <link name="$(arg prefix)base"/>
  <link name="$(arg prefix)tip"/>
  <joint name="$(arg prefix)slide" type="prismatic">
    <parent link="$(arg prefix)base"/><child link="$(arg prefix)tip"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="$(arg length)" effort="1" velocity="1"/>
  </joint>
</robot>
