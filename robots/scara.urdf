<?xml version="1.0"?>
<!--
  scara.urdf - 2-DOF planar SCARA-style arm (the two-link model of Figure 1 of the
  DQ-FABRIK paper).
  Dimensions: link lengths 0.4 m and 0.3 m, base column 0.3 m; limits +-170 deg on both
  joints. These are the paper's model numbers plus round values chosen for this project
  (column height, masses, efforts, velocities and visual sizes are nominal).
  Convention: z up; both joints rotate about +z in the plane z = 0.3 m; zero pose = arm
  stretched along +x. tool0 is the arm tip (0.7, 0, 0.3) with the orientation of link_2
  (x along the last link, z up).
-->
<robot name="scara">

  <material name="joint_dark"><color rgba="0.18 0.18 0.2 1"/></material>
  <material name="base_dark"><color rgba="0.28 0.28 0.3 1"/></material>
  <material name="flange_steel"><color rgba="0.62 0.63 0.66 1"/></material>
  <material name="scara_white"><color rgba="0.9 0.9 0.88 1"/></material>
  <material name="scara_blue"><color rgba="0.2 0.4 0.7 1"/></material>

  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.1027" rpy="0 0 0"/>
      <mass value="12"/>
      <inertia ixx="0.101332" ixy="0" ixz="0" iyy="0.101332" iyz="0" izz="0.0521613"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.14" length="0.02"/></geometry>
      <material name="base_dark"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.135" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.23"/></geometry>
      <material name="scara_blue"/>
    </visual>
  </link>

  <link name="link_1">
    <inertial>
      <origin xyz="0.084 0 0" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.00631542" ixy="0" ixz="0" iyy="0.0668004" iyz="0" izz="0.0688016"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.075" length="0.1"/></geometry>
      <material name="joint_dark"/>
    </visual>
    <visual>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <geometry><box size="0.4 0.08 0.04"/></geometry>
      <material name="scara_white"/>
    </visual>
  </link>

  <link name="link_2">
    <inertial>
      <origin xyz="0.0569 0 0" rpy="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="0.00282613" ixy="0" ixz="0" iyy="0.0230935" iyz="0" izz="0.0236282"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.09"/></geometry>
      <material name="joint_dark"/>
    </visual>
    <visual>
      <origin xyz="0.145 0 0" rpy="0 0 0"/>
      <geometry><box size="0.29 0.06 0.034"/></geometry>
      <material name="scara_white"/>
    </visual>
    <visual>
      <origin xyz="0.295 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.028" length="0.01"/></geometry>
      <material name="flange_steel"/>
    </visual>
  </link>

  <link name="tool0"/>

  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.967059728" upper="2.967059728" effort="40" velocity="3.141593"/>
    <!-- -170 .. 170 deg, 180 deg/s -->
  </joint>

  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.967059728" upper="2.967059728" effort="20" velocity="3.141593"/>
    <!-- -170 .. 170 deg, 180 deg/s -->
  </joint>

  <joint name="flange" type="fixed">
    <parent link="link_2"/>
    <child link="tool0"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
  </joint>

</robot>
