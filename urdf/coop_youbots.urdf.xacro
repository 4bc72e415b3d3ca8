<?xml version="1.0"?>
<!-- Two youBots holding one object (the paper's cooperative system); mm1_ is the master. -->
<robot name="coop_youbots" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <!-- base_heading: bounded (the paper's [-pi, pi], the default) or continuous (no bounds) -->
  <xacro:arg name="base_heading" default="bounded"/>
  <xacro:include filename="youbot.xacro"/>
  <xacro:youbot_materials/>
  <link name="world"/>
  <xacro:youbot prefix="mm1_" parent="world" heading="$(arg base_heading)"/>
  <xacro:youbot prefix="mm2_" parent="world" heading="$(arg base_heading)"/>
</robot>
