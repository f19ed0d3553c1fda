<?xml version="1.0"?>
<!-- Three-axis desktop arm exported with a broken axis: elbow_pitch_joint has a
     zero-length axis vector. -->
<robot name="desktop_3dof_zero_axis">
  <link name="base_link"/>
  <joint name="base_yaw_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="5" velocity="2"/>
  </joint>
  <link name="shoulder_link"/>
  <joint name="shoulder_pitch_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0.04" rpy="1.570796 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="1.5" effort="5" velocity="2"/>
  </joint>
  <link name="upper_arm_link"/>
  <joint name="elbow_pitch_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="0.15 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 0"/>
    <limit lower="-2.0" upper="2.0" effort="5" velocity="2"/>
  </joint>
  <link name="forearm_link"/>
  <joint name="forearm-tool0" type="fixed">
    <parent link="forearm_link"/>
    <child link="tool0"/>
    <origin xyz="0.15 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tool0"/>
</robot>
