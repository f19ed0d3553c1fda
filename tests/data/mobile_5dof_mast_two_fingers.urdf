<?xml version="1.0"?>
<!-- Mobile manipulator: omnidirectional base with a five-axis arm whose joint
     ranges all exclude zero (calibrated-from-end-stop convention), a pan/tilt
     camera mast on the base (a revolute branch shorter than the arm), and a
     gripper with two independently actuated revolute fingers. -->
<robot name="mobile_5dof">
  <link name="base_footprint"/>
  <joint name="base_footprint_joint" type="fixed">
    <origin xyz="0 0 0.084" rpy="0 0 0"/>
    <parent link="base_footprint"/>
    <child link="base_link"/>
  </joint>
  <link name="base_link">
    <visual>
      <geometry><box size="0.58 0.38 0.1"/></geometry>
    </visual>
    <collision>
      <geometry><box size="0.58 0.38 0.1"/></geometry>
    </collision>
    <inertial>
      <mass value="22.0"/>
      <origin xyz="0 0 0"/>
      <inertia ixx="0.28" ixy="0" ixz="0" iyy="0.63" iyz="0" izz="0.83"/>
    </inertial>
  </link>

  <!-- camera mast: two revolute joints, a shorter branch than the arm -->
  <joint name="camera_mast_joint" type="fixed">
    <origin xyz="-0.2 0 0.05" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="camera_mast_link"/>
  </joint>
  <link name="camera_mast_link">
    <visual><geometry><cylinder radius="0.02" length="0.6"/></geometry>
      <origin xyz="0 0 0.3" rpy="0 0 0"/></visual>
  </link>
  <joint name="camera_pan_joint" type="revolute">
    <origin xyz="0 0 0.6" rpy="0 0 0"/>
    <parent link="camera_mast_link"/>
    <child link="camera_pan_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6" upper="2.6" effort="2" velocity="1.5"/>
  </joint>
  <link name="camera_pan_link"/>
  <joint name="camera_tilt_joint" type="revolute">
    <origin xyz="0 0 0.04" rpy="0 0 0"/>
    <parent link="camera_pan_link"/>
    <child link="camera_link"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.9" upper="1.2" effort="2" velocity="1.5"/>
  </joint>
  <link name="camera_link">
    <visual><geometry><box size="0.03 0.12 0.03"/></geometry></visual>
  </link>
  <joint name="camera_optical_joint" type="fixed">
    <origin xyz="0.015 0 0" rpy="-1.570796 0 -1.570796"/>
    <parent link="camera_link"/>
    <child link="camera_optical_frame"/>
  </joint>
  <link name="camera_optical_frame"/>

  <!-- arm -->
  <joint name="arm_mount_joint" type="fixed">
    <origin xyz="0.143 0 0.046" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="arm_link_0"/>
  </joint>
  <link name="arm_link_0">
    <visual><geometry><box size="0.16 0.16 0.07"/></geometry></visual>
  </link>
  <joint name="arm_joint_1" type="revolute">
    <origin xyz="0.024 0 0.096" rpy="0 0 2.9496"/>
    <parent link="arm_link_0"/>
    <child link="arm_link_1"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.0101" upper="5.8401" effort="9.5" velocity="1.5"/>
  </joint>
  <link name="arm_link_1">
    <visual><geometry><cylinder radius="0.06" length="0.1"/></geometry></visual>
  </link>
  <joint name="arm_joint_2" type="revolute">
    <origin xyz="0.033 0 0.019" rpy="0 -1.1345 0"/>
    <parent link="arm_link_1"/>
    <child link="arm_link_2"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0101" upper="2.618" effort="9.5" velocity="1.5"/>
  </joint>
  <link name="arm_link_2">
    <visual><geometry><box size="0.05 0.07 0.155"/></geometry>
      <origin xyz="0 0 0.0775" rpy="0 0 0"/></visual>
  </link>
  <joint name="arm_joint_3" type="revolute">
    <origin xyz="0 0 0.155" rpy="0 2.5482 0"/>
    <parent link="arm_link_2"/>
    <child link="arm_link_3"/>
    <axis xyz="0 1 0"/>
    <limit lower="-5.0265" upper="-0.0157" effort="6.0" velocity="1.5"/>
  </joint>
  <link name="arm_link_3">
    <visual><geometry><box size="0.05 0.06 0.135"/></geometry>
      <origin xyz="0 0 0.0675" rpy="0 0 0"/></visual>
  </link>
  <joint name="arm_joint_4" type="revolute">
    <origin xyz="0 0 0.135" rpy="0 -1.7890 0"/>
    <parent link="arm_link_3"/>
    <child link="arm_link_4"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0221" upper="3.4292" effort="2.0" velocity="1.5"/>
  </joint>
  <link name="arm_link_4">
    <visual><geometry><box size="0.05 0.05 0.08"/></geometry></visual>
  </link>
  <joint name="arm_joint_5" type="revolute">
    <origin xyz="-0.002 0 0.13" rpy="0 0 2.9234"/>
    <parent link="arm_link_4"/>
    <child link="arm_link_5"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.1106" upper="5.6416" effort="1.0" velocity="1.5"/>
  </joint>
  <link name="arm_link_5">
    <visual><geometry><cylinder radius="0.03" length="0.03"/></geometry></visual>
  </link>

  <!-- gripper with two independent revolute fingers -->
  <joint name="gripper_palm_joint" type="fixed">
    <origin xyz="0 0 0.045" rpy="0 0 1.570796"/>
    <parent link="arm_link_5"/>
    <child link="gripper_palm_link"/>
  </joint>
  <link name="gripper_palm_link">
    <visual><geometry><box size="0.1 0.04 0.03"/></geometry></visual>
  </link>
  <joint name="gripper_finger_joint_l" type="revolute">
    <origin xyz="0.02 0 0.02" rpy="0 0 0"/>
    <parent link="gripper_palm_link"/>
    <child link="gripper_finger_link_l"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.2" upper="0.7" effort="1" velocity="0.5"/>
  </joint>
  <link name="gripper_finger_link_l">
    <visual><geometry><box size="0.01 0.02 0.05"/></geometry>
      <origin xyz="0 0 0.025" rpy="0 0 0"/></visual>
  </link>
  <joint name="gripper_finger_joint_r" type="revolute">
    <origin xyz="-0.02 0 0.02" rpy="0 0 3.141593"/>
    <parent link="gripper_palm_link"/>
    <child link="gripper_finger_link_r"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.2" upper="0.7" effort="1" velocity="0.5"/>
  </joint>
  <link name="gripper_finger_link_r">
    <visual><geometry><box size="0.01 0.02 0.05"/></geometry>
      <origin xyz="0 0 0.025" rpy="0 0 0"/></visual>
  </link>
</robot>
