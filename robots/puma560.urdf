<?xml version="1.0"?>
<!--
  puma560.urdf - Unimation PUMA 560, 6-DOF, spherical wrist.
  Kinematics: standard DH table of P. Corke's Robotics Toolbox (mdl_puma560), from
  Corke & Armstrong-Helouvry, "A search for consensus among model parameters reported for
  the PUMA 560 robot", ICRA 1994, and Armstrong, Khatib & Burdick 1986:
      i  theta  d        a       alpha
      1  q1     0        0       +90 deg
      2  q2     0        0.4318  0
      3  q3     0.15005  0.0203  -90 deg
      4  q4     0.4318   0       +90 deg
      5  q5     0        0       -90 deg
      6  q6     0        0       0
  Base: DH frame 0 (intersection of axes 1 and 2) is 0.6604 m (26 in) above base_link
  (floor). Tool: tool0 = DH frame 6 moved 0.05625 m along z6 (wrist centre to flange,
  d6 of the PUMA table in Fu, Gonzalez & Lee, "Robotics", 1987), i.e.
      T_base_tool0 = Tz(0.6604) * T_DH(q) * Tz(0.05625).
  Joint limits (deg): q1 -160..160, q2 -45..225, q3 -225..45, q4 -110..170,
  q5 -100..100, q6 -266..266, as published in mdl_puma560 (from Wang & Chen, IEEE T-RA
  7(4), 1991) for exactly these joint senses.
  Masses of links 2..6 from Armstrong et al. 1986 (17.4, 4.8, 0.82, 0.34, 0.09 kg);
  link 1 and base masses, efforts and velocities are nominal; inertias are those of the
  visual primitives (uniform density), not the published ones.
  Convention: z up. Zero pose = DH zero, the "L" pose: upper arm along +x, forearm
  straight up (+z), shoulder offset d3 towards -y, flange (tool0 z) pointing up.
  Joint axes in the zero pose: z, -y, -y, z, -y, z (the DH z(i-1) axes; positive angles
  as in the DH model). Joint frames stay parallel to base_link in the zero pose. Each
  joint origin is a point on its DH axis: joint_2 at the shoulder (axes 1/2 meet),
  joint_3 where the elbow axis meets its common normal with axis 4, joint_5 at the wrist
  centre; the roll joints 1, 4 and 6 sit midway along their axis between the previous
  and the next point (floor-shoulder, elbow-wrist, wrist-flange). Sliding an origin along
  its own axis does not change the kinematics.
-->
<robot name="puma560">

  <material name="joint_dark"><color rgba="0.18 0.18 0.2 1"/></material>
  <material name="base_dark"><color rgba="0.28 0.28 0.3 1"/></material>
  <material name="flange_steel"><color rgba="0.62 0.63 0.66 1"/></material>
  <material name="puma_ivory"><color rgba="0.86 0.84 0.76 1"/></material>
  <material name="puma_grey"><color rgba="0.55 0.57 0.6 1"/></material>

  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.1345" rpy="0 0 0"/>
      <mass value="30"/>
      <inertia ixx="0.431324" ixy="0" ixz="0" iyy="0.431324" iyz="0" izz="0.304025"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.015" rpy="0 0 0"/>
      <geometry><cylinder radius="0.2" length="0.03"/></geometry>
      <material name="base_dark"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.1701" rpy="0 0 0"/>
      <geometry><cylinder radius="0.12" length="0.2802"/></geometry>
      <material name="puma_grey"/>
    </visual>
  </link>

  <link name="link_1">
    <inertial>
      <origin xyz="0 0 0.1402" rpy="0 0 0"/>
      <mass value="13"/>
      <inertia ixx="0.164219" ixy="0" ixz="0" iyy="0.164219" iyz="0" izz="0.082112"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.125" length="0.04"/></geometry>
      <material name="joint_dark"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.1651" rpy="0 0 0"/>
      <geometry><cylinder radius="0.11" length="0.2902"/></geometry>
      <material name="puma_ivory"/>
    </visual>
  </link>

  <link name="link_2">
    <inertial>
      <origin xyz="0.0544 -0.1353 0" rpy="0 0 0"/>
      <mass value="17.4"/>
      <inertia ixx="0.266354" ixy="0.0991608" ixz="0" iyy="0.315352" iyz="0" izz="0.479204"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.1 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.115" length="0.37"/></geometry>
      <material name="joint_dark"/>
    </visual>
    <visual>
      <origin xyz="0.2159 -0.24 0" rpy="0 0 0"/>
      <geometry><box size="0.4318 0.08 0.15"/></geometry>
      <material name="puma_ivory"/>
    </visual>
  </link>

  <link name="link_3">
    <inertial>
      <origin xyz="0.0078 -0.0337 0.0276" rpy="0 0 0"/>
      <mass value="4.8"/>
      <inertia ixx="0.0336057" ixy="-0.00126576" ixz="-0.00164991" iyy="0.0264874" iyz="-0.00446686" izz="0.0204525"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.055 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.08" length="0.19"/></geometry>
      <material name="joint_dark"/>
    </visual>
    <visual>
      <origin xyz="0.02015 0 0.02" rpy="0 0 0"/>
      <geometry><box size="0.1003 0.1 0.14"/></geometry>
      <material name="puma_ivory"/>
    </visual>
    <visual>
      <origin xyz="0.0203 0 0.14295" rpy="0 0 0"/>
      <geometry><cylinder radius="0.055" length="0.1059"/></geometry>
      <material name="puma_ivory"/>
    </visual>
  </link>

  <link name="link_4">
    <inertial>
      <origin xyz="0 0 0.0649" rpy="0 0 0"/>
      <mass value="0.82"/>
      <inertia ixx="0.00323763" ixy="0" ixz="0" iyy="0.00323763" iyz="0" izz="0.00103709"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.04"/></geometry>
      <material name="joint_dark"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.09545" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.1509"/></geometry>
      <material name="puma_ivory"/>
    </visual>
  </link>

  <link name="link_5">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.34"/>
      <inertia ixx="0.000432596" ixy="0" ixz="0" iyy="0.00030917" iyz="0" izz="0.000432596"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.045" length="0.11"/></geometry>
      <material name="joint_dark"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.04"/></geometry>
      <material name="puma_ivory"/>
    </visual>
  </link>

  <link name="link_6">
    <inertial>
      <origin xyz="0 0 0.0159" rpy="0 0 0"/>
      <mass value="0.09"/>
      <inertia ixx="2.83551e-05" ixy="0" ixz="0" iyy="2.83551e-05" iyz="0" izz="4.59652e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.011" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.01825"/></geometry>
      <material name="joint_dark"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.024125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.008"/></geometry>
      <material name="flange_steel"/>
    </visual>
  </link>

  <link name="tool0"/>

  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0.3302" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.792526803" upper="2.792526803" effort="97.6" velocity="3.141593"/>
    <!-- -160 .. 160 deg, 180 deg/s -->
  </joint>

  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0 0 0.3302" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.785398163" upper="3.926990817" effort="186.4" velocity="3.141593"/>
    <!-- -45 .. 225 deg, 180 deg/s -->
  </joint>

  <joint name="joint_3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0.4318 -0.15005 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.926990817" upper="0.785398163" effort="89.4" velocity="3.141593"/>
    <!-- -225 .. 45 deg, 180 deg/s -->
  </joint>

  <joint name="joint_4" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0.0203 0 0.2159" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.919862177" upper="2.967059728" effort="24.2" velocity="6.283185"/>
    <!-- -110 .. 170 deg, 360 deg/s -->
  </joint>

  <joint name="joint_5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0 0 0.2159" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.745329252" upper="1.745329252" effort="20.1" velocity="6.283185"/>
    <!-- -100 .. 100 deg, 360 deg/s -->
  </joint>

  <joint name="joint_6" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0 0 0.028125" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.642575810" upper="4.642575810" effort="21.3" velocity="6.283185"/>
    <!-- -266 .. 266 deg, 360 deg/s -->
  </joint>

  <joint name="flange" type="fixed">
    <parent link="link_6"/>
    <child link="tool0"/>
    <origin xyz="0 0 0.028125" rpy="0 0 0"/>
  </joint>

</robot>
