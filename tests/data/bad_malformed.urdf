<?xml version="1.0"?>
<!-- Truncated export: the file ends in the middle of a joint element. -->
<robot name="truncated_arm">
  <link name="base_link"/>
  <link name="link_1"/>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"
    <limit lower="-3.14" upper="3.14" effort="10" velocity="1"/>
