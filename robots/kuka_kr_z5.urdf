<?xml version="1.0"?>
<!--
  kuka_kr_z5.urdf - KUKA KR-style 6-DOF industrial arm with joint 5 about +z
  (a wrist yaw instead of the real pitch; the paper's Figure 7 (a) model).
  Identical to kuka_kr_y5.urdf except for the axis of joint_5 (and the housing drawn on it).
  Dimensions: KUKA KR 6 R700 sixx (KR AGILUS) datasheet: A2 is 400 mm above the
  mounting face and 25 mm in front of A1, upper arm A2-A3 315 mm, elbow offset A3-A4
  35 mm, forearm A3-wrist 365 mm, wrist centre-flange 80 mm (reach 706.7 mm).
  Limits and speeds: datasheet ranges A1 +-170, A2 -190..+45, A3 -120..+156, A4 +-185,
  A5 +-120, A6 +-350 deg; 360, 300, 360, 381, 388, 615 deg/s. Masses (total about the
  datasheet's 50 kg), efforts and visual sizes are nominal.
  Convention: z up, x forward. Zero pose = KUKA HOME (A2 = -90, A3 = +90): upper arm
  vertical, forearm horizontal along +x, flange facing +x. tool0 is the flange centre,
  z out of the flange (+x in the zero pose), x down.
  Joint axes in the zero pose: z, y, y, x, z, x, all right-handed, so relative to
  the KUKA controller: q1 = -A1, q2 = A2 + 90 deg, q3 = A3 - 90 deg, q4 = -A4, q5 = A5,
  q6 = -A6, and the limits here are the datasheet ranges mapped that way:
  q2 -100..135, q3 -210..66 deg.
  Joint frames stay parallel to base_link in the zero pose. Origins: joint_2 and joint_3
  on their axes in the arm plane, joint_5 at the wrist centre; the roll joints 1, 4 and
  6 sit midway along their own axis between the previous and the next point (sliding
  an origin along its axis does not change the kinematics).
-->
<robot name="kuka_kr_z5">

  <material name="joint_dark"><color rgba="0.18 0.18 0.2 1"/></material>
  <material name="base_dark"><color rgba="0.28 0.28 0.3 1"/></material>
  <material name="flange_steel"><color rgba="0.62 0.63 0.66 1"/></material>
  <material name="kuka_orange"><color rgba="0.96 0.45 0 1"/></material>

  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.0809" rpy="0 0 0"/>
      <mass value="10"/>
      <inertia ixx="0.0620533" ixy="0" ixz="0" iyy="0.0620533" iyz="0" izz="0.0632829"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><box size="0.26 0.26 0.02"/></geometry>
      <material name="base_dark"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.1" length="0.16"/></geometry>
      <material name="kuka_orange"/>
    </visual>
  </link>

  <link name="link_1">
    <inertial>
      <origin xyz="0.0031 0 0.0991" rpy="0 0 0"/>
      <mass value="13"/>
      <inertia ixx="0.10111" ixy="0" ixz="-0.00301184" iyy="0.0991364" iyz="0" izz="0.0608286"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.105" length="0.04"/></geometry>
      <material name="joint_dark"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.07" rpy="0 0 0"/>
      <geometry><cylinder radius="0.095" length="0.1"/></geometry>
      <material name="kuka_orange"/>
    </visual>
    <visual>
      <origin xyz="0.0075 0 0.175" rpy="0 0 0"/>
      <geometry><box size="0.155 0.17 0.11"/></geometry>
      <material name="kuka_orange"/>
    </visual>
  </link>

  <link name="link_2">
    <inertial>
      <origin xyz="0 0 0.0695" rpy="0 0 0"/>
      <mass value="11"/>
      <inertia ixx="0.140792" ixy="0" ixz="0" iyy="0.12573" iyz="0" izz="0.0366744"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.07" length="0.21"/></geometry>
      <material name="joint_dark"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.1575" rpy="0 0 0"/>
      <geometry><box size="0.09 0.09 0.315"/></geometry>
      <material name="kuka_orange"/>
    </visual>
  </link>

  <link name="link_3">
    <inertial>
      <origin xyz="0.0235 0 0.021" rpy="0 0 0"/>
      <mass value="8.5"/>
      <inertia ixx="0.0259688" ixy="0" ixz="-0.00302606" iyy="0.0359329" iyz="0" izz="0.0422314"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.06" length="0.18"/></geometry>
      <material name="joint_dark"/>
    </visual>
    <visual>
      <origin xyz="0.01 0 0.0425" rpy="0 0 0"/>
      <geometry><box size="0.14 0.13 0.085"/></geometry>
      <material name="kuka_orange"/>
    </visual>
    <visual>
      <origin xyz="0.12375 0 0.035" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.05" length="0.0875"/></geometry>
      <material name="kuka_orange"/>
    </visual>
  </link>

  <link name="link_4">
    <inertial>
      <origin xyz="0.0632 0 0" rpy="0 0 0"/>
      <mass value="4.5"/>
      <inertia ixx="0.00510932" ixy="0" ixz="0" iyy="0.0138361" iyz="0" izz="0.0138361"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.055" length="0.03"/></geometry>
      <material name="joint_dark"/>
    </visual>
    <visual>
      <origin xyz="0.08375 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.045" length="0.1375"/></geometry>
      <material name="kuka_orange"/>
    </visual>
  </link>

  <link name="link_5">
    <inertial>
      <origin xyz="0.0052 0 0" rpy="0 0 0"/>
      <mass value="2.3"/>
      <inertia ixx="0.00290754" ixy="0" ixz="0" iyy="0.00303192" iyz="0" izz="0.0020286"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.042" length="0.11"/></geometry>
      <material name="joint_dark"/>
    </visual>
    <visual>
      <origin xyz="0.0225 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.036" length="0.045"/></geometry>
      <material name="kuka_orange"/>
    </visual>
  </link>

  <link name="link_6">
    <inertial>
      <origin xyz="0.0235 0 0" rpy="0 0 0"/>
      <mass value="0.7"/>
      <inertia ixx="0.000347691" ixy="0" ixz="0" iyy="0.000249125" iyz="0" izz="0.000249125"/>
    </inertial>
    <visual>
      <origin xyz="0.0185 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.03" length="0.027"/></geometry>
      <material name="joint_dark"/>
    </visual>
    <visual>
      <origin xyz="0.036 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.035" length="0.008"/></geometry>
      <material name="flange_steel"/>
    </visual>
  </link>

  <link name="tool0"/>

  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.967059728" upper="2.967059728" effort="150" velocity="6.283185"/>
    <!-- -170 .. 170 deg, 360 deg/s -->
  </joint>

  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0.025 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.745329252" upper="2.356194490" effort="150" velocity="5.235988"/>
    <!-- -100 .. 135 deg, 300 deg/s -->
  </joint>

  <joint name="joint_3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0 0 0.315" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.665191429" upper="1.151917306" effort="75" velocity="6.283185"/>
    <!-- -210 .. 66 deg, 360 deg/s -->
  </joint>

  <joint name="joint_4" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0.1825 0 0.035" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.228859116" upper="3.228859116" effort="12" velocity="6.649704"/>
    <!-- -185 .. 185 deg, 381 deg/s -->
  </joint>

  <joint name="joint_5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0.1825 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.094395102" upper="2.094395102" effort="12" velocity="6.771877"/>
    <!-- -120 .. 120 deg, 388 deg/s -->
  </joint>

  <joint name="joint_6" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0.04 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-6.108652382" upper="6.108652382" effort="6.5" velocity="10.733775"/>
    <!-- -350 .. 350 deg, 615 deg/s -->
  </joint>

  <joint name="flange" type="fixed">
    <parent link="link_6"/>
    <child link="tool0"/>
    <origin xyz="0.04 0 0" rpy="0 1.5707963267948966 0"/>
  </joint>

</robot>
