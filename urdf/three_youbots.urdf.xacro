<?xml version="1.0"?>
<!-- Three youBots holding one object (K = 3): mm1_ is the master. Their bases all move in the world frame. -->
<robot name="three_youbots" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:include filename="youbot.xacro"/>
  <xacro:youbot_materials/>
  <link name="world"/>
  <xacro:youbot prefix="mm1_" parent="world"/>
  <xacro:youbot prefix="mm2_" parent="world"/>
  <xacro:youbot prefix="mm3_" parent="world"/>
</robot>
