<?xml version="1.0"?>
<!-- Six-axis industrial arm in ROS-Industrial style (link_1..link_6, tool0) with an
     adaptive two-finger gripper on tool0: one actuated finger joint and five joints
     that mimic it. Joints are deliberately listed out of kinematic order and all
     links come after the joints. Axes include 0 0 -1 and a non-unit 0 2 0. -->
<robot name="irb_style_6dof" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <!-- gripper joints first, as a xacro include would emit them -->
  <joint name="gripper_right_inner_finger_joint" type="revolute">
    <origin xyz="0 0.0376 0.043" rpy="0 0 0"/>
    <parent link="gripper_right_outer_finger"/>
    <child link="gripper_right_inner_finger"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.8757" upper="0.8757" velocity="2.0" effort="1000"/>
    <mimic joint="gripper_finger_joint" multiplier="-1" offset="0"/>
  </joint>
  <joint name="gripper_finger_joint" type="revolute">
    <origin xyz="0 -0.0306 0.0549" rpy="0 0 3.141593"/>
    <parent link="gripper_base_link"/>
    <child link="gripper_left_outer_knuckle"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.8" velocity="2.0" effort="1000"/>
  </joint>
  <joint name="joint_4" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0.1 0 0.07" rpy="0 1.570796 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-3.49" upper="3.49" effort="0" velocity="5.0"/>
  </joint>
  <joint name="gripper_left_outer_finger_joint" type="fixed">
    <origin xyz="0 0.0315 -0.0041" rpy="0 0 0"/>
    <parent link="gripper_left_outer_knuckle"/>
    <child link="gripper_left_outer_finger"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0.05 0 0.145" rpy="0 0 0"/>
    <axis xyz="0 2 0"/>
    <limit lower="-1.92" upper="1.92" effort="0" velocity="4.3"/>
  </joint>
  <joint name="gripper_tcp_joint" type="fixed">
    <origin xyz="0 0 0.1489" rpy="0 0 0"/>
    <parent link="gripper_base_link"/>
    <child link="gripper_tcp"/>
  </joint>
  <joint name="joint_6-tool0" type="fixed">
    <parent link="link_6"/>
    <child link="tool0"/>
    <origin xyz="0 0 0" rpy="0 1.570796 0"/>
  </joint>
  <joint name="gripper_left_inner_knuckle_joint" type="revolute">
    <origin xyz="0 -0.0127 0.06142" rpy="0 0 3.141593"/>
    <parent link="gripper_base_link"/>
    <child link="gripper_left_inner_knuckle"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.8757" velocity="2.0" effort="1000"/>
    <mimic joint="gripper_finger_joint" multiplier="1" offset="0"/>
  </joint>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0.145" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.87" upper="2.87" effort="0" velocity="4.3"/>
  </joint>
  <joint name="gripper_right_outer_knuckle_joint" type="revolute">
    <origin xyz="0 0.0306 0.0549" rpy="0 0 0"/>
    <parent link="gripper_base_link"/>
    <child link="gripper_right_outer_knuckle"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.81" velocity="2.0" effort="1000"/>
    <mimic joint="gripper_finger_joint" multiplier="1" offset="0"/>
  </joint>
  <joint name="joint_6" type="continuous">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0.072 0 0" rpy="0.3 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="0" velocity="7.0"/>
  </joint>
  <joint name="base_link-base" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="base"/>
  </joint>
  <joint name="gripper_right_outer_finger_joint" type="fixed">
    <origin xyz="0 0.0315 -0.0041" rpy="0 0 0"/>
    <parent link="gripper_right_outer_knuckle"/>
    <child link="gripper_right_outer_finger"/>
  </joint>
  <joint name="joint_5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0 0 0.202" rpy="0 -1.570796 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.09" upper="2.09" effort="0" velocity="5.5"/>
  </joint>
  <joint name="gripper_coupler_joint" type="fixed">
    <origin xyz="0 0 0.011" rpy="0 0 -1.570796"/>
    <parent link="tool0"/>
    <child link="gripper_base_link"/>
  </joint>
  <joint name="gripper_left_inner_finger_joint" type="revolute">
    <origin xyz="0 -0.0376 0.043" rpy="0 0 0"/>
    <parent link="gripper_left_outer_finger"/>
    <child link="gripper_left_inner_finger"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.8757" upper="0.8757" velocity="2.0" effort="1000"/>
    <mimic joint="gripper_finger_joint" multiplier="-1" offset="0"/>
  </joint>
  <!-- the forearm joint cannot pass through zero -->
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0 0 0.27" rpy="-0.2 0.1 1.2"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.0" upper="-0.5" effort="0" velocity="4.3"/>
  </joint>
  <joint name="gripper_right_inner_knuckle_joint" type="revolute">
    <origin xyz="0 0.0127 0.06142" rpy="0 0 0"/>
    <parent link="gripper_base_link"/>
    <child link="gripper_right_inner_knuckle"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.8757" velocity="2.0" effort="1000"/>
    <mimic joint="gripper_finger_joint" multiplier="1" offset="0"/>
  </joint>

  <link name="gripper_right_inner_knuckle">
    <visual><geometry><box size="0.02 0.01 0.05"/></geometry></visual>
  </link>
  <link name="link_3">
    <visual><geometry><box size="0.12 0.12 0.12"/></geometry></visual>
    <collision><geometry><box size="0.12 0.12 0.12"/></geometry></collision>
  </link>
  <link name="gripper_left_inner_finger">
    <visual><geometry><box size="0.02 0.01 0.04"/></geometry></visual>
  </link>
  <link name="gripper_base_link">
    <visual><geometry><cylinder radius="0.04" length="0.06"/></geometry>
      <origin xyz="0 0 0.03" rpy="0 0 0"/></visual>
    <inertial>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <mass value="0.22"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0002"/>
    </inertial>
  </link>
  <link name="gripper_right_outer_finger">
    <visual><geometry><box size="0.02 0.01 0.05"/></geometry></visual>
  </link>
  <link name="link_5">
    <visual><geometry><cylinder radius="0.04" length="0.09"/></geometry></visual>
  </link>
  <link name="tool0"/>
  <link name="gripper_left_outer_knuckle">
    <visual><geometry><box size="0.02 0.01 0.03"/></geometry></visual>
  </link>
  <link name="link_1">
    <visual><geometry><cylinder radius="0.09" length="0.29"/></geometry></visual>
    <collision><geometry><cylinder radius="0.09" length="0.29"/></geometry></collision>
  </link>
  <link name="gripper_right_outer_knuckle">
    <visual><geometry><box size="0.02 0.01 0.03"/></geometry></visual>
  </link>
  <link name="base"/>
  <link name="link_6">
    <visual><geometry><cylinder radius="0.03" length="0.02"/></geometry></visual>
  </link>
  <link name="gripper_left_outer_finger">
    <visual><geometry><box size="0.02 0.01 0.05"/></geometry></visual>
  </link>
  <link name="base_link">
    <visual><geometry><box size="0.25 0.25 0.1"/></geometry>
      <origin xyz="0 0 0.05" rpy="0 0 0"/></visual>
  </link>
  <link name="gripper_tcp"/>
  <link name="link_4">
    <visual><geometry><cylinder radius="0.05" length="0.2"/></geometry></visual>
  </link>
  <link name="gripper_right_inner_finger">
    <visual><geometry><box size="0.02 0.01 0.04"/></geometry></visual>
  </link>
  <link name="gripper_left_inner_knuckle">
    <visual><geometry><box size="0.02 0.01 0.05"/></geometry></visual>
  </link>
  <link name="link_2">
    <visual><geometry><box size="0.08 0.08 0.27"/></geometry>
      <origin xyz="0 0 0.135" rpy="0 0 0"/></visual>
  </link>
</robot>
