<?xml version="1.0"?>
<!--
  ur5.urdf - Universal Robots UR5 (CB-series) 6-DOF arm, offset (non-spherical) wrist.
  Kinematics: Universal Robots' published DH parameters ("Parameters for calculations of
  kinematics and dynamics", universal-robots.com):
      i  d         a         alpha
      1  0.089159  0         +90 deg
      2  0         -0.425    0
      3  0         -0.39225  0
      4  0.10915   0         +90 deg
      5  0.09465   0         -90 deg
      6  0.0823    0         0
  base_link = UR's DH base frame turned 180 deg about z (the usual ROS base_link of a UR),
  tool0 = DH frame 6:  T_base_tool0 = Rz(180 deg) * T_DH(q).
  Limits: +-360 deg on every joint; 180 deg/s; efforts 150 Nm (joints 1-3) and 28 Nm
  (wrists); link masses 3.7, 8.393, 2.33, 1.219, 1.219, 0.1879 kg (UR's table). Base mass
  and all inertias (uniform-density visual primitives) are nominal.
  Convention: z up. Zero pose = DH zero: arm stretched horizontally along +x at the
  shoulder height 0.089159 m, wrist offsets towards +y then down, flange facing +y.
  tool0: z out of the flange (+y in the zero pose).
  Joint axes in the zero pose: z, y, y, y, -z, y. Joint frames stay parallel to
  base_link in the zero pose; joints 2-6 sit at the DH frame origins O1..O5; joint_1
  sits on its axis halfway between the mounting face and the shoulder (any point on the
  axis gives the same kinematics). The link tubes are drawn at the real arm's lateral
  offsets (upper arm 0.136 m, forearm 0.016 m towards +y), which the DH model folds into d4.
-->
<robot name="ur5">

  <material name="joint_dark"><color rgba="0.18 0.18 0.2 1"/></material>
  <material name="base_dark"><color rgba="0.28 0.28 0.3 1"/></material>
  <material name="flange_steel"><color rgba="0.62 0.63 0.66 1"/></material>
  <material name="ur_blue"><color rgba="0.45 0.68 0.86 1"/></material>
  <material name="ur_grey"><color rgba="0.78 0.8 0.82 1"/></material>

  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.00575833" ixy="0" ixz="0" iyy="0.00575833" iyz="0" izz="0.01125"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.075" length="0.02"/></geometry>
      <material name="base_dark"/>
    </visual>
  </link>

  <link name="link_1">
    <inertial>
      <origin xyz="0 0 0.0085" rpy="0 0 0"/>
      <mass value="3.7"/>
      <inertia ixx="0.00480413" ixy="0" ixz="0" iyy="0.00480413" iyz="0" izz="0.00679906"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0014205" rpy="0 0 0"/>
      <geometry><cylinder radius="0.062" length="0.052"/></geometry>
      <material name="ur_blue"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.036" rpy="0 0 0"/>
      <geometry><cylinder radius="0.055" length="0.017159"/></geometry>
      <material name="ur_grey"/>
    </visual>
  </link>

  <link name="link_2">
    <inertial>
      <origin xyz="0.1208 0.1074 0" rpy="0 0 0"/>
      <mass value="8.393"/>
      <inertia ixx="0.0259634" ixy="-0.0288115" ixz="0" iyy="0.174161" iyz="0" izz="0.188332"/>
    </inertial>
    <visual>
      <origin xyz="0 0.07 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.062" length="0.17"/></geometry>
      <material name="ur_blue"/>
    </visual>
    <visual>
      <origin xyz="0.2125 0.13585 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.045" length="0.425"/></geometry>
      <material name="ur_grey"/>
    </visual>
  </link>

  <link name="link_3">
    <inertial>
      <origin xyz="0.1155 0.0424 0" rpy="0 0 0"/>
      <mass value="2.33"/>
      <inertia ixx="0.00563409" ixy="0.00706427" ixz="0" iyy="0.0409565" iyz="0" izz="0.044454"/>
    </inertial>
    <visual>
      <origin xyz="0 0.08 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.05" length="0.15"/></geometry>
      <material name="ur_blue"/>
    </visual>
    <visual>
      <origin xyz="0.196125 0.01615 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.037" length="0.39225"/></geometry>
      <material name="ur_grey"/>
    </visual>
  </link>

  <link name="link_4">
    <inertial>
      <origin xyz="0 0.0363 0" rpy="0 0 0"/>
      <mass value="1.219"/>
      <inertia ixx="0.00236216" ixy="0" ixz="0" iyy="0.00102867" iyz="0" izz="0.00236216"/>
    </inertial>
    <visual>
      <origin xyz="0 0.025 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.042" length="0.11"/></geometry>
      <material name="ur_blue"/>
    </visual>
    <visual>
      <origin xyz="0 0.094575 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.036" length="0.02915"/></geometry>
      <material name="ur_grey"/>
    </visual>
  </link>

  <link name="link_5">
    <inertial>
      <origin xyz="0 0 -0.0201" rpy="0 0 0"/>
      <mass value="1.219"/>
      <inertia ixx="0.00237392" ixy="0" ixz="0" iyy="0.00237392" iyz="0" izz="0.00099289"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.042" length="0.09"/></geometry>
      <material name="ur_blue"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.069825" rpy="0 0 0"/>
      <geometry><cylinder radius="0.036" length="0.04965"/></geometry>
      <material name="ur_grey"/>
    </visual>
  </link>

  <link name="link_6">
    <inertial>
      <origin xyz="0 0.0185 0" rpy="0 0 0"/>
      <mass value="0.1879"/>
      <inertia ixx="0.000312024" ixy="0" ixz="0" iyy="0.000163058" iyz="0" izz="0.000312024"/>
    </inertial>
    <visual>
      <origin xyz="0 0.01615 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.042" length="0.1163"/></geometry>
      <material name="ur_blue"/>
    </visual>
    <visual>
      <origin xyz="0 0.0783 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.032" length="0.008"/></geometry>
      <material name="flange_steel"/>
    </visual>
  </link>

  <link name="tool0"/>

  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0.0445795" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307" upper="6.283185307" effort="150" velocity="3.141593"/>
    <!-- -360 .. 360 deg, 180 deg/s -->
  </joint>

  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0 0 0.0445795" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.283185307" upper="6.283185307" effort="150" velocity="3.141593"/>
    <!-- -360 .. 360 deg, 180 deg/s -->
  </joint>

  <joint name="joint_3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0.425 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.283185307" upper="6.283185307" effort="150" velocity="3.141593"/>
    <!-- -360 .. 360 deg, 180 deg/s -->
  </joint>

  <joint name="joint_4" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0.39225 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.283185307" upper="6.283185307" effort="28" velocity="3.141593"/>
    <!-- -360 .. 360 deg, 180 deg/s -->
  </joint>

  <joint name="joint_5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0 0.10915 0" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-6.283185307" upper="6.283185307" effort="28" velocity="3.141593"/>
    <!-- -360 .. 360 deg, 180 deg/s -->
  </joint>

  <joint name="joint_6" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0 0 -0.09465" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.283185307" upper="6.283185307" effort="28" velocity="3.141593"/>
    <!-- -360 .. 360 deg, 180 deg/s -->
  </joint>

  <joint name="flange" type="fixed">
    <parent link="link_6"/>
    <child link="tool0"/>
    <origin xyz="0 0.0823 0" rpy="1.5707963267948966 0 3.141592653589793"/>
  </joint>

</robot>
