<?xml version="1.0"?>
<!-- Six-axis arm on a floor-mounted linear track (7th axis). The prismatic track
     joint lies between world and the arm, so any chain from world to the arm's tool
     must be rejected; a chain based on the carriage is a plain 6-DOF arm. -->
<robot name="linear_track_6dof">
  <link name="world"/>
  <joint name="world_to_track" type="fixed">
    <parent link="world"/>
    <child link="track_base_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="track_base_link">
    <visual><geometry><box size="4.5 0.4 0.15"/></geometry>
      <origin xyz="2.0 0 0.075" rpy="0 0 0"/></visual>
  </link>
  <joint name="linear_track_joint" type="prismatic">
    <parent link="track_base_link"/>
    <child link="track_carriage_link"/>
    <origin xyz="0 0 0.15" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0.0" upper="4.0" effort="2000" velocity="1.0"/>
  </joint>
  <link name="track_carriage_link">
    <visual><geometry><box size="0.6 0.5 0.05"/></geometry></visual>
  </link>
  <joint name="carriage_to_robot" type="fixed">
    <parent link="track_carriage_link"/>
    <child link="robot_base_link"/>
    <origin xyz="0 0 0.025" rpy="0 0 1.570796"/>
  </joint>
  <link name="robot_base_link">
    <visual><geometry><cylinder radius="0.15" length="0.2"/></geometry>
      <origin xyz="0 0 0.1" rpy="0 0 0"/></visual>
  </link>
  <joint name="robot_joint_1" type="revolute">
    <parent link="robot_base_link"/>
    <child link="robot_link_1"/>
    <origin xyz="0 0 0.33" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.967" upper="2.967" effort="0" velocity="3.67"/>
  </joint>
  <link name="robot_link_1"/>
  <joint name="robot_joint_2" type="revolute">
    <parent link="robot_link_1"/>
    <child link="robot_link_2"/>
    <origin xyz="0.05 0 0" rpy="1.570796 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.745" upper="2.53" effort="0" velocity="3.32"/>
  </joint>
  <link name="robot_link_2"/>
  <joint name="robot_joint_3" type="revolute">
    <parent link="robot_link_2"/>
    <child link="robot_link_3"/>
    <origin xyz="0 0.44 0" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-2.45" upper="4.0" effort="0" velocity="3.9"/>
  </joint>
  <link name="robot_link_3"/>
  <joint name="robot_joint_4" type="revolute">
    <parent link="robot_link_3"/>
    <child link="robot_link_4"/>
    <origin xyz="0 0.035 0" rpy="-1.570796 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-3.316" upper="3.316" effort="0" velocity="6.98"/>
  </joint>
  <link name="robot_link_4"/>
  <joint name="robot_joint_5" type="revolute">
    <parent link="robot_link_4"/>
    <child link="robot_link_5"/>
    <origin xyz="0 0 0.42" rpy="1.570796 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-2.18" upper="2.18" effort="0" velocity="7.85"/>
  </joint>
  <link name="robot_link_5"/>
  <joint name="robot_joint_6" type="revolute">
    <parent link="robot_link_5"/>
    <child link="robot_link_6"/>
    <origin xyz="0 -0.08 0" rpy="-1.570796 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-6.283" upper="6.283" effort="0" velocity="10.5"/>
  </joint>
  <link name="robot_link_6"/>
  <joint name="robot_joint_6-flange" type="fixed">
    <parent link="robot_link_6"/>
    <child link="robot_flange"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="robot_flange"/>
  <joint name="robot_flange-tool0" type="fixed">
    <parent link="robot_flange"/>
    <child link="robot_tool0"/>
    <origin xyz="0 0 0" rpy="3.141593 -1.570796 0"/>
  </joint>
  <link name="robot_tool0"/>
</robot>
