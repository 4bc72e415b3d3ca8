<?xml version="1.0"?>
<!-- One KUKA youBot (the project's "youbot" team member): its base joints start from its root link
     "world"; a team prefixes every name and places that root in the team's world. -->
<robot name="youbot" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:include filename="youbot.xacro"/>
  <xacro:youbot_materials/>
  <link name="world"/>
  <xacro:youbot prefix="" parent="world"/>
</robot>
