<?xml version="1.0" ?>
<!-- Seven-axis ultralight arm in the style of exporter-generated vendor URDFs:
     odd-numbered joints are continuous (infinite rotation), every joint frame has
     an rpy origin with exporter noise (3.1416, 1.5708, tiny residuals), several
     axes are written non-normalised ("0 0 2", "0 0 -0.5"), joints come in a
     scrambled order and links are listed after the joints. The end-effector frame
     is two fixed frames below the last joint. -->
<robot name="gen3_style_7dof">
  <joint name="joint_5" type="continuous">
    <origin xyz="0 0.20843 -0.006375" rpy="1.5708 2.2204E-16 -6.1232E-17"/>
    <parent link="forearm_link"/>
    <child link="spherical_wrist_1_link"/>
    <axis xyz="0 0 2"/>
    <limit effort="13" velocity="1.2218"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <origin xyz="0 0.005375 -0.12838" rpy="1.5708 2.1343E-17 -1.1102E-16"/>
    <parent link="shoulder_link"/>
    <child link="half_arm_1_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.41" upper="2.41" effort="39" velocity="1.3963"/>
  </joint>
  <joint name="end_effector" type="fixed">
    <origin xyz="0 0 -0.0615" rpy="3.14159265358979 1.09937E-32 0"/>
    <parent link="bracelet_link"/>
    <child link="end_effector_link"/>
  </joint>
  <joint name="joint_7" type="continuous">
    <origin xyz="0 -0.10593 -0.00017505" rpy="-1.5708 -5.5511E-17 9.6396E-17"/>
    <parent link="spherical_wrist_2_link"/>
    <child link="bracelet_link"/>
    <axis xyz="0 0 -0.5"/>
    <limit effort="13" velocity="1.2218"/>
  </joint>
  <joint name="joint_1" type="continuous">
    <origin xyz="0 0 0.15643" rpy="-3.1416 0.0 0.0"/>
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <axis xyz="0 0 1"/>
    <limit effort="39" velocity="1.3963"/>
  </joint>
  <joint name="joint_6" type="revolute">
    <origin xyz="0 0.00017505 -0.10593" rpy="-1.5708 0.0 0.0"/>
    <parent link="spherical_wrist_1_link"/>
    <child link="spherical_wrist_2_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.23" upper="2.23" effort="9" velocity="1.2218"/>
  </joint>
  <joint name="tool_frame_joint" type="fixed">
    <origin xyz="0 0 0.12" rpy="0 0 1.570796"/>
    <parent link="end_effector_link"/>
    <child link="tool_frame"/>
  </joint>
  <joint name="joint_3" type="continuous">
    <origin xyz="0 -0.21038 -0.006375" rpy="-1.5708 1.2326E-32 -2.9122E-16"/>
    <parent link="half_arm_1_link"/>
    <child link="half_arm_2_link"/>
    <axis xyz="0 0 2"/>
    <limit effort="39" velocity="1.3963"/>
  </joint>
  <joint name="joint_4" type="revolute">
    <origin xyz="0 0.006375 -0.21038" rpy="1.5708 -6.6954E-17 -1.6653E-16"/>
    <parent link="half_arm_2_link"/>
    <child link="forearm_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.66" upper="2.66" effort="39" velocity="1.3963"/>
  </joint>

  <link name="spherical_wrist_2_link">
    <inertial>
      <origin xyz="1.1E-06 0.010419 -0.01432" rpy="0 0 0"/>
      <mass value="0.678"/>
      <inertia ixx="0.00100" ixy="-3.4E-08" ixz="-1.4E-08" iyy="0.00066" iyz="-0.00023" izz="0.00078"/>
    </inertial>
    <visual><geometry><cylinder radius="0.045" length="0.1"/></geometry></visual>
  </link>
  <link name="base_link">
    <inertial>
      <origin xyz="-0.000648 -0.000166 0.084487" rpy="0 0 0"/>
      <mass value="1.697"/>
      <inertia ixx="0.00457" ixy="1E-06" ixz="0.000157" iyy="0.00449" iyz="5E-06" izz="0.00241"/>
    </inertial>
    <visual><geometry><cylinder radius="0.05" length="0.15"/></geometry>
      <origin xyz="0 0 0.075" rpy="0 0 0"/></visual>
  </link>
  <link name="forearm_link">
    <visual><geometry><cylinder radius="0.045" length="0.2"/></geometry></visual>
  </link>
  <link name="end_effector_link"/>
  <link name="half_arm_1_link">
    <visual><geometry><cylinder radius="0.05" length="0.2"/></geometry></visual>
  </link>
  <link name="bracelet_link">
    <visual><geometry><cylinder radius="0.045" length="0.06"/></geometry></visual>
  </link>
  <link name="tool_frame"/>
  <link name="shoulder_link">
    <visual><geometry><cylinder radius="0.05" length="0.13"/></geometry></visual>
  </link>
  <link name="spherical_wrist_1_link">
    <visual><geometry><cylinder radius="0.045" length="0.1"/></geometry></visual>
  </link>
  <link name="half_arm_2_link">
    <visual><geometry><cylinder radius="0.05" length="0.2"/></geometry></visual>
  </link>
</robot>
