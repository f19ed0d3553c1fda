<?xml version="1.0" encoding="utf-8"?>
<!-- Six-axis collaborative arm in the style of a ROS-Industrial "*_description"
     package: table-mounted world frame, a REP-103 "base" frame, an inertia frame
     rotated by pi, and the flange / tool0 convention at the wrist. Mesh files are
     referenced but not shipped: loaders must not need them. -->
<robot name="ur_style_6dof">
  <link name="world"/>
  <joint name="world_joint" type="fixed">
    <parent link="world"/>
    <child link="base_link"/>
    <origin xyz="0.25 -0.1 0.78" rpy="0 0 0.5"/>
  </joint>

  <link name="base_link"/>
  <link name="base_link_inertia">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 3.141593"/>
      <geometry>
        <mesh filename="package://ur_style_description/meshes/visual/base.dae"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 3.141593"/>
      <geometry>
        <mesh filename="package://ur_style_description/meshes/collision/base.stl"/>
      </geometry>
    </collision>
    <inertial>
      <mass value="4.0"/>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <inertia ixx="0.00443333" ixy="0.0" ixz="0.0" iyy="0.00443333" iyz="0.0" izz="0.0072"/>
    </inertial>
  </link>
  <link name="shoulder_link">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 3.141593"/>
      <geometry>
        <mesh filename="package://ur_style_description/meshes/visual/shoulder.dae"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 3.141593"/>
      <geometry>
        <cylinder radius="0.075" length="0.178"/>
      </geometry>
    </collision>
    <inertial>
      <mass value="3.761"/>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <inertia ixx="0.0103" ixy="0.0" ixz="0.0" iyy="0.0103" iyz="0.0" izz="0.0067"/>
    </inertial>
  </link>
  <link name="upper_arm_link">
    <visual>
      <origin xyz="0 0 0.138" rpy="1.570796 0 -1.570796"/>
      <geometry>
        <mesh filename="package://ur_style_description/meshes/visual/upperarm.dae"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="-0.21 0 0.138" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.42"/>
      </geometry>
    </collision>
    <inertial>
      <mass value="8.058"/>
      <origin xyz="-0.2125 0.0 0.138" rpy="0 1.570796 0"/>
      <inertia ixx="0.1338" ixy="0.0" ixz="0.0" iyy="0.1338" iyz="0.0" izz="0.0151"/>
    </inertial>
  </link>
  <link name="forearm_link">
    <visual>
      <origin xyz="0 0 0.007" rpy="1.570796 0 -1.570796"/>
      <geometry>
        <mesh filename="package://ur_style_description/meshes/visual/forearm.dae"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="-0.19 0 0.007" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.05" length="0.38"/>
      </geometry>
    </collision>
    <inertial>
      <mass value="2.846"/>
      <origin xyz="-0.1961 0.0 0.007" rpy="0 1.570796 0"/>
      <inertia ixx="0.0312" ixy="0.0" ixz="0.0" iyy="0.0312" iyz="0.0" izz="0.0041"/>
    </inertial>
  </link>
  <link name="wrist_1_link">
    <visual>
      <origin xyz="0 0 -0.127" rpy="1.570796 0 0"/>
      <geometry>
        <mesh filename="package://ur_style_description/meshes/visual/wrist1.dae"/>
      </geometry>
    </visual>
    <inertial>
      <mass value="1.37"/>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <inertia ixx="0.0025" ixy="0.0" ixz="0.0" iyy="0.0025" iyz="0.0" izz="0.0021"/>
    </inertial>
  </link>
  <link name="wrist_2_link">
    <visual>
      <origin xyz="0 0 -0.0997" rpy="0 0 0"/>
      <geometry>
        <mesh filename="package://ur_style_description/meshes/visual/wrist2.dae"/>
      </geometry>
    </visual>
    <inertial>
      <mass value="1.3"/>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <inertia ixx="0.0025" ixy="0.0" ixz="0.0" iyy="0.0025" iyz="0.0" izz="0.0021"/>
    </inertial>
  </link>
  <link name="wrist_3_link">
    <visual>
      <origin xyz="0 0 -0.0989" rpy="1.570796 0 0"/>
      <geometry>
        <mesh filename="package://ur_style_description/meshes/visual/wrist3.dae"/>
      </geometry>
    </visual>
    <inertial>
      <mass value="0.365"/>
      <origin xyz="0 0 -0.0229" rpy="0 0 0"/>
      <inertia ixx="0.00026" ixy="0.0" ixz="0.0" iyy="0.00026" iyz="0.0" izz="0.00037"/>
    </inertial>
  </link>

  <!-- ROS-I base joint: fixed, base_link -> base (REP-103 frame, not on the arm path) -->
  <joint name="base_link-base_fixed_joint" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 3.141593"/>
    <parent link="base_link"/>
    <child link="base"/>
  </joint>
  <link name="base"/>

  <joint name="base_link-base_link_inertia" type="fixed">
    <parent link="base_link"/>
    <child link="base_link_inertia"/>
    <origin xyz="0 0 0" rpy="0 0 3.14159"/>
  </joint>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link_inertia"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0.1555" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185" upper="6.283185" effort="150.0" velocity="3.14"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0" rpy="1.570796 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185" upper="6.283185" effort="150.0" velocity="3.14"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="-0.4185 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141593" upper="3.141593" effort="150.0" velocity="3.14"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="-0.3862 0 0.1311" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185" upper="6.283185" effort="28.0" velocity="6.28"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 -0.1018 -2.088e-11" rpy="1.570796 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185" upper="6.283185" effort="28.0" velocity="6.28"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0.0961 -1.971e-11" rpy="1.570796 3.141593 3.141593"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185" upper="6.283185" effort="28.0" velocity="6.28"/>
    <dynamics damping="0" friction="0"/>
  </joint>

  <link name="flange"/>
  <joint name="wrist_3-flange" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="flange"/>
    <origin xyz="0 0 0" rpy="0 -1.570796 -1.570796"/>
  </joint>
  <link name="tool0"/>
  <joint name="flange-tool0" type="fixed">
    <origin xyz="0 0 0" rpy="1.570796 0 1.570796"/>
    <parent link="flange"/>
    <child link="tool0"/>
  </joint>
</robot>
