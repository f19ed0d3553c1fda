<?xml version="1.0"?>
<!--
  iiwa7.urdf - KUKA LBR iiwa 7 R800 style 7-DOF redundant arm (S-R-S).
  Dimensions: KUKA LBR iiwa 7 R800 specification: mounting face to A2 340 mm, A2-A4
  400 mm, A4-A6 400 mm, A6-flange 126 mm (reach 800 mm).
  Limits (deg): A1 +-170, A2 +-120, A3 +-170, A4 +-120, A5 +-170, A6 +-120, A7 +-175;
  speeds 98, 98, 100, 130, 140, 180, 180 deg/s; max torques 176, 176, 110, 110, 110, 40,
  40 Nm (same specification). Link masses (total about the datasheet's 23.9 kg) and
  inertias (uniform-density visual primitives) are nominal.
  DH model used for the check (standard DH, all a = 0):
      i  d      alpha          i  d      alpha
      1  0.34   -90 deg        5  0.4    -90 deg
      2  0      +90 deg        6  0      +90 deg
      3  0.4    +90 deg        7  0.126  0
      4  0      -90 deg
  T_base_tool0 = T_DH(q) (no base or tool change).
  Convention: z up. Zero pose = arm straight up, flange facing up; tool0 is the flange
  centre (0, 0, 1.266) with z out of the flange. Joint axes in the zero pose:
  z, y, z, -y, z, y, z (joint 4 about -y, the sense of the real A4).
  Joint frames stay parallel to base_link in the zero pose. The pitch joints 2, 4, 6 sit
  at their axis intersections (0.34, 0.74, 1.14 m); the roll joints 1, 3, 5, 7 sit midway
  along their axis between the previous and the next point (0.17, 0.54, 0.94, 1.203 m);
  sliding an origin along its own axis does not change the kinematics.
-->
<robot name="iiwa7">

  <material name="joint_dark"><color rgba="0.18 0.18 0.2 1"/></material>
  <material name="base_dark"><color rgba="0.28 0.28 0.3 1"/></material>
  <material name="flange_steel"><color rgba="0.62 0.63 0.66 1"/></material>
  <material name="iiwa_white"><color rgba="0.93 0.93 0.92 1"/></material>
  <material name="kuka_orange"><color rgba="0.96 0.45 0 1"/></material>

  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.0702" rpy="0 0 0"/>
      <mass value="4.5"/>
      <inertia ixx="0.0204685" ixy="0" ixz="0" iyy="0.0204685" iyz="0" izz="0.0226898"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.12" length="0.02"/></geometry>
      <material name="base_dark"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.085" rpy="0 0 0"/>
      <geometry><cylinder radius="0.095" length="0.13"/></geometry>
      <material name="iiwa_white"/>
    </visual>
  </link>

  <link name="link_1">
    <inertial>
      <origin xyz="0 0 0.0706" rpy="0 0 0"/>
      <mass value="3.9"/>
      <inertia ixx="0.0202228" ixy="0" ixz="0" iyy="0.0202228" iyz="0" izz="0.0158767"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.099" length="0.04"/></geometry>
      <material name="kuka_orange"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.095" rpy="0 0 0"/>
      <geometry><cylinder radius="0.087" length="0.15"/></geometry>
      <material name="iiwa_white"/>
    </visual>
  </link>

  <link name="link_2">
    <inertial>
      <origin xyz="0 0 0.0382" rpy="0 0 0"/>
      <mass value="3.9"/>
      <inertia ixx="0.0253216" ixy="0" ixz="0" iyy="0.0226235" iyz="0" izz="0.0154625"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.085" length="0.19"/></geometry>
      <material name="kuka_orange"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.09" rpy="0 0 0"/>
      <geometry><cylinder radius="0.075" length="0.18"/></geometry>
      <material name="iiwa_white"/>
    </visual>
  </link>

  <link name="link_3">
    <inertial>
      <origin xyz="0 0 0.0845" rpy="0 0 0"/>
      <mass value="3.3"/>
      <inertia ixx="0.0186979" ixy="0" ixz="0" iyy="0.0186979" iyz="0" izz="0.0092709"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.084" length="0.04"/></geometry>
      <material name="kuka_orange"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.11" rpy="0 0 0"/>
      <geometry><cylinder radius="0.072" length="0.18"/></geometry>
      <material name="iiwa_white"/>
    </visual>
  </link>

  <link name="link_4">
    <inertial>
      <origin xyz="0 0 0.0399" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.0173622" ixy="0" ixz="0" iyy="0.0156877" iyz="0" izz="0.00918174"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.075" length="0.17"/></geometry>
      <material name="kuka_orange"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.09" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.18"/></geometry>
      <material name="iiwa_white"/>
    </visual>
  </link>

  <link name="link_5">
    <inertial>
      <origin xyz="0 0 0.0836" rpy="0 0 0"/>
      <mass value="2.3"/>
      <inertia ixx="0.0123092" ixy="0" ixz="0" iyy="0.0123092" iyz="0" izz="0.00487188"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.074" length="0.04"/></geometry>
      <material name="kuka_orange"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.11" rpy="0 0 0"/>
      <geometry><cylinder radius="0.062" length="0.18"/></geometry>
      <material name="iiwa_white"/>
    </visual>
  </link>

  <link name="link_6">
    <inertial>
      <origin xyz="0 0 0.0037" rpy="0 0 0"/>
      <mass value="2.2"/>
      <inertia ixx="0.00583531" ixy="0" ixz="0" iyy="0.0043408" iyz="0" izz="0.00591722"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.065" length="0.15"/></geometry>
      <material name="kuka_orange"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.0215" rpy="0 0 0"/>
      <geometry><cylinder radius="0.055" length="0.043"/></geometry>
      <material name="iiwa_white"/>
    </visual>
  </link>

  <link name="link_7">
    <inertial>
      <origin xyz="0 0 0.0161" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.000926316" ixy="0" ixz="0" iyy="0.000926316" iyz="0" izz="0.000982345"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.054" length="0.04"/></geometry>
      <material name="kuka_orange"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.0375" rpy="0 0 0"/>
      <geometry><cylinder radius="0.042" length="0.035"/></geometry>
      <material name="iiwa_white"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.059" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.008"/></geometry>
      <material name="flange_steel"/>
    </visual>
  </link>

  <link name="tool0"/>

  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0.17" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.967059728" upper="2.967059728" effort="176" velocity="1.710423"/>
    <!-- -170 .. 170 deg, 98 deg/s -->
  </joint>

  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0 0 0.17" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.094395102" upper="2.094395102" effort="176" velocity="1.710423"/>
    <!-- -120 .. 120 deg, 98 deg/s -->
  </joint>

  <joint name="joint_3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.967059728" upper="2.967059728" effort="110" velocity="1.745329"/>
    <!-- -170 .. 170 deg, 100 deg/s -->
  </joint>

  <joint name="joint_4" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.094395102" upper="2.094395102" effort="110" velocity="2.268928"/>
    <!-- -120 .. 120 deg, 130 deg/s -->
  </joint>

  <joint name="joint_5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.967059728" upper="2.967059728" effort="110" velocity="2.443461"/>
    <!-- -170 .. 170 deg, 140 deg/s -->
  </joint>

  <joint name="joint_6" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.094395102" upper="2.094395102" effort="40" velocity="3.141593"/>
    <!-- -120 .. 120 deg, 180 deg/s -->
  </joint>

  <joint name="joint_7" type="revolute">
    <parent link="link_6"/>
    <child link="link_7"/>
    <origin xyz="0 0 0.063" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.054326191" upper="3.054326191" effort="40" velocity="3.141593"/>
    <!-- -175 .. 175 deg, 180 deg/s -->
  </joint>

  <joint name="flange" type="fixed">
    <parent link="link_7"/>
    <child link="tool0"/>
    <origin xyz="0 0 0.063" rpy="0 0 0"/>
  </joint>

</robot>
