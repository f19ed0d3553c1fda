<?xml version="1.0"?>
<!--
  planar3.urdf - 3-DOF planar arm.
  Dimensions: link lengths 0.35, 0.30, 0.20 m; limits +-160 deg on all joints (project
  specification). Base height 0.1 m, masses, efforts, velocities and visual sizes are
  nominal round values.
  Convention: z up; all three joints rotate about +z in the plane z = 0.1 m; zero pose =
  arm stretched along +x. tool0 is the arm tip (0.85, 0, 0.1) with the orientation of
  link_3 (x along the last link, z up).
-->
<robot name="planar3">

  <material name="joint_dark"><color rgba="0.18 0.18 0.2 1"/></material>
  <material name="base_dark"><color rgba="0.28 0.28 0.3 1"/></material>
  <material name="flange_steel"><color rgba="0.62 0.63 0.66 1"/></material>
  <material name="planar_grey"><color rgba="0.8 0.82 0.85 1"/></material>
  <material name="planar_green"><color rgba="0.25 0.55 0.4 1"/></material>

  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.0217" rpy="0 0 0"/>
      <mass value="5"/>
      <inertia ixx="0.0147672" ixy="0" ixz="0" iyy="0.0147672" iyz="0" izz="0.02628"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.12" length="0.02"/></geometry>
      <material name="base_dark"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.0425" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.045"/></geometry>
      <material name="planar_green"/>
    </visual>
  </link>

  <link name="link_1">
    <inertial>
      <origin xyz="0.0843 0 0" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.00261609" ixy="0" ixz="0" iyy="0.0398639" iyz="0" izz="0.0409146"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.07"/></geometry>
      <material name="joint_dark"/>
    </visual>
    <visual>
      <origin xyz="0.175 0 0" rpy="0 0 0"/>
      <geometry><box size="0.35 0.06 0.035"/></geometry>
      <material name="planar_grey"/>
    </visual>
  </link>

  <link name="link_2">
    <inertial>
      <origin xyz="0.0733 0 0" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.00136042" ixy="0" ixz="0" iyy="0.019728" iyz="0" izz="0.0200535"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.07"/></geometry>
      <material name="joint_dark"/>
    </visual>
    <visual>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <geometry><box size="0.3 0.05 0.035"/></geometry>
      <material name="planar_grey"/>
    </visual>
  </link>

  <link name="link_3">
    <inertial>
      <origin xyz="0.0446 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.000554003" ixy="0" ixz="0" iyy="0.00447552" iyz="0" izz="0.00448402"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.07"/></geometry>
      <material name="joint_dark"/>
    </visual>
    <visual>
      <origin xyz="0.095 0 0" rpy="0 0 0"/>
      <geometry><box size="0.19 0.04 0.035"/></geometry>
      <material name="planar_grey"/>
    </visual>
    <visual>
      <origin xyz="0.195 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.022" length="0.01"/></geometry>
      <material name="flange_steel"/>
    </visual>
  </link>

  <link name="tool0"/>

  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.792526803" upper="2.792526803" effort="30" velocity="3.141593"/>
    <!-- -160 .. 160 deg, 180 deg/s -->
  </joint>

  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0.35 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.792526803" upper="2.792526803" effort="20" velocity="3.141593"/>
    <!-- -160 .. 160 deg, 180 deg/s -->
  </joint>

  <joint name="joint_3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.792526803" upper="2.792526803" effort="10" velocity="3.141593"/>
    <!-- -160 .. 160 deg, 180 deg/s -->
  </joint>

  <joint name="flange" type="fixed">
    <parent link="link_3"/>
    <child link="tool0"/>
    <origin xyz="0.2 0 0" rpy="0 0 0"/>
  </joint>

</robot>
