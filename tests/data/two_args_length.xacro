<?xml version="1.0"?>
<!-- Included by two_args.urdf.xacro: declares its second argument. -->
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:arg name="length" default="0.5"/>
</robot>
