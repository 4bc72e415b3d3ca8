<?xml version="1.0"?>
<!-- A sliding arm with a two-finger gripper whose fingers are coupled by <mimic> tags, for
     tests/test_mimic.py. finger_left (prismatic along y) is the one actuated finger:
       finger_right        = -1 x finger_left + 0.01     (prismatic, the opposite way)
       finger_left_distal  = 10 x finger_left + 0.1      (revolute, on finger_left's own chain)
       finger_right_distal = 10 x finger_right - 0.1     (continuous, a follower of a follower:
                                                          = -10 x finger_left)
     The followers' limits narrow the leader's: finger_right in [-0.03, 0] holds finger_left in
     [0.01, 0.04], finger_left_distal <= 0.45 holds it <= 0.035, so finger_left: [0.01, 0.035]
     (its own limits are [0, 0.04]). End-effector frames: tip_left, tip_right. -->
<robot name="mimic_gripper">
  <link name="world"/>
  <link name="carriage"/>
  <link name="upper"/>
  <link name="fore"/>
  <link name="hand"/>
  <link name="palm"/>
  <link name="left_finger"/>
  <link name="left_distal"/>
  <link name="tip_left"/>
  <link name="right_finger"/>
  <link name="right_distal"/>
  <link name="tip_right"/>
  <joint name="slide" type="prismatic">
    <parent link="world"/><child link="carriage"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="shoulder" type="revolute">
    <parent link="carriage"/><child link="upper"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="1" velocity="1"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="fore"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="wrist" type="revolute">
    <parent link="fore"/><child link="hand"/>
    <origin xyz="0.3 0 0" rpy="0.3 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="palm_mount" type="fixed">
    <parent link="hand"/><child link="palm"/>
    <origin xyz="0.05 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="finger_left" type="prismatic">
    <parent link="palm"/><child link="left_finger"/>
    <origin xyz="0.05 0.02 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="1" velocity="1"/>
  </joint>
  <joint name="finger_left_distal" type="revolute">
    <parent link="left_finger"/><child link="left_distal"/>
    <origin xyz="0.04 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="0.45" effort="1" velocity="1"/>
    <mimic joint="finger_left" multiplier="10" offset="0.1"/>
  </joint>
  <joint name="tip_left_mount" type="fixed">
    <parent link="left_distal"/><child link="tip_left"/>
    <origin xyz="0.03 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="finger_right" type="prismatic">
    <parent link="palm"/><child link="right_finger"/>
    <origin xyz="0.05 -0.02 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.03" upper="0" effort="1" velocity="1"/>
    <mimic joint="finger_left" multiplier="-1" offset="0.01"/>
  </joint>
  <joint name="finger_right_distal" type="continuous">
    <parent link="right_finger"/><child link="right_distal"/>
    <origin xyz="0.04 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <mimic joint="finger_right" multiplier="10" offset="-0.1"/>
  </joint>
  <joint name="tip_right_mount" type="fixed">
    <parent link="right_distal"/><child link="tip_right"/>
    <origin xyz="0.03 0 0" rpy="0 0 0"/>
  </joint>
</robot>
