<?xml version="1.0"?>
<!-- Six-axis assistive arm with a non-spherical, 55-degree "curved" wrist. The wrist
     joints turn about oblique axes written directly in the joint frame, not unit
     length ("0.3 0 0.4", "0 -0.5 0.866"); joint 1 turns about -z. Joints 1, 4 and 6
     are continuous. A fixed end-effector frame follows the last joint. -->
<robot name="curved_wrist_6dof">
  <link name="root"/>
  <joint name="connect_root_and_world" type="fixed">
    <parent link="root"/>
    <child link="arm_base_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="arm_base_link">
    <visual><geometry><cylinder radius="0.045" length="0.15"/></geometry>
      <origin xyz="0 0 0.075" rpy="0 0 0"/></visual>
  </link>
  <joint name="arm_joint_1" type="continuous">
    <parent link="arm_base_link"/>
    <child link="arm_link_1"/>
    <axis xyz="0 0 -1"/>
    <limit effort="40" velocity="0.6283"/>
    <origin xyz="0 0 0.15675" rpy="0 3.141593 0"/>
  </joint>
  <link name="arm_link_1">
    <visual><geometry><cylinder radius="0.045" length="0.12"/></geometry></visual>
  </link>
  <joint name="arm_joint_2" type="revolute">
    <parent link="arm_link_1"/>
    <child link="arm_link_2"/>
    <axis xyz="0 0 1"/>
    <limit effort="80" lower="0.82030" upper="5.46288" velocity="0.6283"/>
    <origin xyz="0 0.0016 -0.11875" rpy="-1.570796 0 3.141593"/>
  </joint>
  <link name="arm_link_2">
    <visual><geometry><cylinder radius="0.04" length="0.41"/></geometry></visual>
  </link>
  <joint name="arm_joint_3" type="revolute">
    <parent link="arm_link_2"/>
    <child link="arm_link_3"/>
    <axis xyz="0 0 1"/>
    <limit effort="40" lower="0.33161" upper="5.95157" velocity="0.6283"/>
    <origin xyz="0 -0.410 0" rpy="0 3.141593 0"/>
  </joint>
  <link name="arm_link_3">
    <visual><geometry><cylinder radius="0.035" length="0.2"/></geometry></visual>
  </link>
  <joint name="arm_joint_4" type="continuous">
    <parent link="arm_link_3"/>
    <child link="arm_link_4"/>
    <axis xyz="0 0 1"/>
    <limit effort="20" velocity="0.8378"/>
    <origin xyz="0 0.2073 -0.0114" rpy="-1.570796 0 3.141593"/>
  </joint>
  <link name="arm_link_4">
    <visual><geometry><cylinder radius="0.03" length="0.1"/></geometry></visual>
  </link>
  <joint name="arm_joint_5" type="revolute">
    <parent link="arm_link_4"/>
    <child link="arm_link_5"/>
    <axis xyz="0.3 0 0.4"/>
    <limit effort="20" lower="-2.8" upper="2.8" velocity="0.8378"/>
    <origin xyz="0 -0.03703 -0.06414" rpy="1.0472 0 3.141593"/>
  </joint>
  <link name="arm_link_5">
    <visual><geometry><cylinder radius="0.03" length="0.1"/></geometry></visual>
  </link>
  <joint name="arm_joint_6" type="continuous">
    <parent link="arm_link_5"/>
    <child link="arm_link_6"/>
    <axis xyz="0 -0.5 0.866"/>
    <limit effort="20" velocity="0.8378"/>
    <origin xyz="0 -0.03703 -0.06414" rpy="1.0472 0 3.141593"/>
  </joint>
  <link name="arm_link_6">
    <visual><geometry><cylinder radius="0.04" length="0.05"/></geometry></visual>
  </link>
  <joint name="arm_joint_end_effector" type="fixed">
    <parent link="arm_link_6"/>
    <child link="arm_end_effector"/>
    <origin xyz="0 0 -0.16" rpy="3.141593 0 1.570796"/>
  </joint>
  <link name="arm_end_effector"/>
</robot>
