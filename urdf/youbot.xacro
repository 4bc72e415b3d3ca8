<?xml version="1.0"?>
<!--
  One KUKA youBot mobile manipulator as in Hernandez-Barragan et al. (2021):
  an omnidirectional base (prismatic x, prismatic y, revolute theta, all in the world
  frame on the floor), a fixed mount bTm and the 5-DOF arm of the paper's Table 1 in
  standard Denavit-Hartenberg form: joint i+1 sits at xyz (a_i, 0, d_i), rpy (alpha_i, 0, 0)
  of link i, so that the URDF chain is exactly Rz(theta) Tz(d) Tx(a) Rx(alpha) per row.
  Arm limits: the KUKA ranges converted to the paper's DH zero (reconstruction 5.1,
  Proposal B); platform box +-2 m (reconstruction 5.2). Visuals are primitives; so is the collision geometry, which covers them.
-->
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">

  <!-- DH table (Table 1), metres and radians -->
  <xacro:property name="a1" value="0.033"/>
  <xacro:property name="d1" value="0.147"/>
  <xacro:property name="a2" value="0.155"/>
  <xacro:property name="a3" value="0.135"/>
  <xacro:property name="d5" value="0.2175"/>
  <!-- bTm with the world frame on the floor (reconstruction 2.3) -->
  <xacro:property name="mount_x" value="0.1662"/>
  <xacro:property name="mount_y" value="0.0"/>
  <xacro:property name="mount_z" value="0.0989"/>

  <xacro:macro name="youbot_materials">
    <material name="youbot_orange"><color rgba="1.0 0.45 0.0 1.0"/></material>
    <material name="youbot_dark"><color rgba="0.15 0.15 0.17 1.0"/></material>
    <material name="youbot_black"><color rgba="0.03 0.03 0.03 1.0"/></material>
    <material name="youbot_grey"><color rgba="0.55 0.55 0.58 1.0"/></material>
  </xacro:macro>

  <xacro:macro name="cyl_visual" params="length radius xyz rpy material">
    <visual>
      <origin xyz="${xyz}" rpy="${rpy}"/>
      <geometry><cylinder length="${length}" radius="${radius}"/></geometry>
      <material name="${material}"/>
    </visual>
  </xacro:macro>

  <xacro:macro name="box_visual" params="size xyz material">
    <visual>
      <origin xyz="${xyz}" rpy="0 0 0"/>
      <geometry><box size="${size}"/></geometry>
      <material name="${material}"/>
    </visual>
  </xacro:macro>

  <!-- Collision geometry: a few primitives that cover the visuals (coopik.collision fits each
       with a capsule, or keeps a box), for base-base, arm-arm, arm-base and self-collision. -->
  <xacro:macro name="cyl_collision" params="length radius xyz rpy">
    <collision>
      <origin xyz="${xyz}" rpy="${rpy}"/>
      <geometry><cylinder length="${length}" radius="${radius}"/></geometry>
    </collision>
  </xacro:macro>

  <xacro:macro name="box_collision" params="size xyz">
    <collision>
      <origin xyz="${xyz}" rpy="0 0 0"/>
      <geometry><box size="${size}"/></geometry>
    </collision>
  </xacro:macro>

  <!-- a light inertial keeps every link valid for tools that want one -->
  <xacro:macro name="light_inertial">
    <inertial>
      <mass value="0.1"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/>
    </inertial>
  </xacro:macro>

  <xacro:macro name="wheel" params="prefix name x y">
    <link name="${prefix}wheel_${name}">
      <xacro:cyl_visual length="0.06" radius="0.0475" xyz="0 0 0" rpy="${pi/2} 0 0" material="youbot_black"/>
      <xacro:light_inertial/>
    </link>
    <joint name="${prefix}wheel_${name}_mount" type="fixed">
      <parent link="${prefix}base_link"/>
      <child link="${prefix}wheel_${name}"/>
      <origin xyz="${x} ${y} 0.0475" rpy="0 0 0"/>
    </joint>
  </xacro:macro>

  <xacro:macro name="arm_joint" params="prefix index parent child xyz rpy lower upper">
    <joint name="${prefix}arm_joint_${index}" type="revolute">
      <parent link="${parent}"/>
      <child link="${child}"/>
      <origin xyz="${xyz}" rpy="${rpy}"/>
      <axis xyz="0 0 1"/>
      <limit lower="${lower}" upper="${upper}" effort="10" velocity="1.5"/>
    </joint>
  </xacro:macro>

  <!-- parent: the link the base moves in (the world); prefix: e.g. mm1_; heading: bounded (the
       paper's theta in [-pi, pi]) or continuous (the base turns without bounds, as a real one) -->
  <xacro:macro name="youbot" params="prefix parent heading:=bounded">

    <!-- omnidirectional base: x, y, theta in the world frame -->
    <link name="${prefix}base_x_link"><xacro:light_inertial/></link>
    <link name="${prefix}base_y_link"><xacro:light_inertial/></link>
    <joint name="${prefix}base_x" type="prismatic">
      <parent link="${parent}"/>
      <child link="${prefix}base_x_link"/>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <axis xyz="1 0 0"/>
      <limit lower="-2.0" upper="2.0" effort="100" velocity="0.8"/>
    </joint>
    <joint name="${prefix}base_y" type="prismatic">
      <parent link="${prefix}base_x_link"/>
      <child link="${prefix}base_y_link"/>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <axis xyz="0 1 0"/>
      <limit lower="-2.0" upper="2.0" effort="100" velocity="0.8"/>
    </joint>
    <xacro:if value="${heading == 'bounded'}">
      <joint name="${prefix}base_theta" type="revolute">
        <parent link="${prefix}base_y_link"/>
        <child link="${prefix}base_link"/>
        <origin xyz="0 0 0" rpy="0 0 0"/>
        <axis xyz="0 0 1"/>
        <limit lower="${-pi}" upper="${pi}" effort="100" velocity="1.0"/>
      </joint>
    </xacro:if>
    <xacro:if value="${heading == 'continuous'}">
      <joint name="${prefix}base_theta" type="continuous">
        <parent link="${prefix}base_y_link"/>
        <child link="${prefix}base_link"/>
        <origin xyz="0 0 0" rpy="0 0 0"/>
        <axis xyz="0 0 1"/>
        <limit effort="100" velocity="1.0"/>
      </joint>
    </xacro:if>
    <xacro:unless value="${heading in ('bounded', 'continuous')}">
      <xacro:error message="heading must be bounded or continuous, got '${heading}'"/>
    </xacro:unless>

    <!-- platform frame b on the floor, under the chassis centre -->
    <link name="${prefix}base_link">
      <xacro:box_visual size="0.58 0.38 0.10" xyz="0 0 0.0963" material="youbot_dark"/>
      <xacro:box_visual size="0.50 0.30 0.012" xyz="0 0 0.1523" material="youbot_grey"/>
      <!-- the footprint from the floor to the top of the plate; the wheels lie inside it -->
      <xacro:box_collision size="0.58 0.38 0.1583" xyz="0 0 0.07915"/>
      <xacro:light_inertial/>
    </link>
    <xacro:wheel prefix="${prefix}" name="fl" x="0.228" y="0.158"/>
    <xacro:wheel prefix="${prefix}" name="fr" x="0.228" y="-0.158"/>
    <xacro:wheel prefix="${prefix}" name="bl" x="-0.228" y="0.158"/>
    <xacro:wheel prefix="${prefix}" name="br" x="-0.228" y="-0.158"/>

    <!-- bTm: a pure translation to DH frame 0 (on the joint-1 axis) -->
    <link name="${prefix}arm_base">
      <xacro:cyl_visual length="0.06" radius="0.075" xyz="0 0 0.088" rpy="0 0 0" material="youbot_orange"/>
      <xacro:cyl_collision length="0.06" radius="0.075" xyz="0 0 0.088" rpy="0 0 0"/>
      <xacro:light_inertial/>
    </link>
    <joint name="${prefix}arm_mount" type="fixed">
      <parent link="${prefix}base_link"/>
      <child link="${prefix}arm_base"/>
      <origin xyz="${mount_x} ${mount_y} ${mount_z}" rpy="0 0 0"/>
    </joint>

    <!-- the arm, standard DH rows of Table 1 -->
    <link name="${prefix}arm_link_1">
      <xacro:cyl_visual length="0.05" radius="0.06" xyz="0 0 0.14" rpy="0 0 0" material="youbot_orange"/>
      <xacro:cyl_collision length="0.05" radius="0.06" xyz="0 0 0.14" rpy="0 0 0"/>
      <xacro:light_inertial/>
    </link>
    <link name="${prefix}arm_link_2">
      <xacro:cyl_visual length="${a2}" radius="0.035" xyz="${a2/2} 0 0" rpy="0 ${pi/2} 0" material="youbot_orange"/>
      <xacro:cyl_visual length="0.09" radius="0.045" xyz="0 0 0" rpy="0 0 0" material="youbot_grey"/>
      <xacro:cyl_collision length="${a2}" radius="0.035" xyz="${a2/2} 0 0" rpy="0 ${pi/2} 0"/>
      <xacro:cyl_collision length="0.09" radius="0.045" xyz="0 0 0" rpy="0 0 0"/>
      <xacro:light_inertial/>
    </link>
    <link name="${prefix}arm_link_3">
      <xacro:cyl_visual length="${a3}" radius="0.03" xyz="${a3/2} 0 0" rpy="0 ${pi/2} 0" material="youbot_orange"/>
      <xacro:cyl_visual length="0.08" radius="0.04" xyz="0 0 0" rpy="0 0 0" material="youbot_grey"/>
      <xacro:cyl_collision length="${a3}" radius="0.03" xyz="${a3/2} 0 0" rpy="0 ${pi/2} 0"/>
      <xacro:cyl_collision length="0.08" radius="0.04" xyz="0 0 0" rpy="0 0 0"/>
      <xacro:light_inertial/>
    </link>
    <link name="${prefix}arm_link_4">
      <xacro:cyl_visual length="0.07" radius="0.035" xyz="0 0 0" rpy="0 0 0" material="youbot_grey"/>
      <xacro:cyl_collision length="0.07" radius="0.035" xyz="0 0 0" rpy="0 0 0"/>
      <xacro:light_inertial/>
    </link>
    <link name="${prefix}arm_link_5">
      <xacro:cyl_visual length="0.12" radius="0.03" xyz="0 0 0.06" rpy="0 0 0" material="youbot_orange"/>
      <xacro:box_visual size="0.02 0.09 0.02" xyz="0 0 0.13" material="youbot_dark"/>
      <xacro:box_visual size="0.012 0.012 0.08" xyz="0 0.035 0.175" material="youbot_dark"/>
      <xacro:box_visual size="0.012 0.012 0.08" xyz="0 -0.035 0.175" material="youbot_dark"/>
      <xacro:cyl_collision length="0.12" radius="0.03" xyz="0 0 0.06" rpy="0 0 0"/>
      <!-- the gripper: one box around the palm and both fingers, z 0.12 .. 0.215 -->
      <xacro:box_collision size="0.02 0.09 0.095" xyz="0 0 0.1675"/>
      <xacro:light_inertial/>
    </link>
    <link name="${prefix}tool"/>

    <xacro:arm_joint prefix="${prefix}" index="1" parent="${prefix}arm_base" child="${prefix}arm_link_1"
                     xyz="0 0 0" rpy="0 0 0" lower="-2.949606" upper="2.949606"/>
    <xacro:arm_joint prefix="${prefix}" index="2" parent="${prefix}arm_link_1" child="${prefix}arm_link_2"
                     xyz="${a1} 0 ${d1}" rpy="${pi/2} 0 0" lower="0.0" upper="2.705260"/>
    <xacro:arm_joint prefix="${prefix}" index="3" parent="${prefix}arm_link_2" child="${prefix}arm_link_3"
                     xyz="${a2} 0 0" rpy="0 0 0" lower="-2.548181" upper="2.635447"/>
    <xacro:arm_joint prefix="${prefix}" index="4" parent="${prefix}arm_link_3" child="${prefix}arm_link_4"
                     xyz="${a3} 0 0" rpy="0 0 0" lower="-0.218166" upper="3.359759"/>
    <xacro:arm_joint prefix="${prefix}" index="5" parent="${prefix}arm_link_4" child="${prefix}arm_link_5"
                     xyz="0 0 0" rpy="${pi/2} 0 0" lower="-2.923426" upper="2.923426"/>
    <joint name="${prefix}tool_joint" type="fixed">
      <parent link="${prefix}arm_link_5"/>
      <child link="${prefix}tool"/>
      <origin xyz="0 0 ${d5}" rpy="0 0 0"/>
    </joint>
  </xacro:macro>
</robot>
