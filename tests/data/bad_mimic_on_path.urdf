<?xml version="1.0"?>
<!-- Four-axis palletizer with a parallelogram linkage modelled as a mimic joint: the
     wrist pitch follows the forearm so the flange stays level. The mimic joint lies
     on the path to the tool, which a serial-chain IK solver must refuse. -->
<robot name="palletizer_4dof">
  <link name="base_link"/>
  <joint name="turret_joint" type="revolute">
    <parent link="base_link"/>
    <child link="turret_link"/>
    <origin xyz="0 0 0.4" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="500" velocity="2.0"/>
  </joint>
  <link name="turret_link"/>
  <joint name="upper_arm_joint" type="revolute">
    <parent link="turret_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0.2 0 0.3" rpy="1.570796 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.7" upper="1.5" effort="500" velocity="2.0"/>
  </joint>
  <link name="upper_arm_link"/>
  <joint name="forearm_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="0 1.1 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.2" upper="1.0" effort="500" velocity="2.0"/>
  </joint>
  <link name="forearm_link"/>
  <joint name="parallel_link_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_link"/>
    <origin xyz="1.2 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.2" upper="1.2" effort="500" velocity="2.0"/>
    <mimic joint="forearm_joint" multiplier="-1.0" offset="0.0"/>
  </joint>
  <link name="wrist_link"/>
  <joint name="flange_rotation_joint" type="revolute">
    <parent link="wrist_link"/>
    <child link="flange_link"/>
    <origin xyz="0.2 0 0" rpy="-1.570796 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-6.28" upper="6.28" effort="100" velocity="5.0"/>
  </joint>
  <link name="flange_link"/>
  <joint name="flange_link-tool0" type="fixed">
    <parent link="flange_link"/>
    <child link="tool0"/>
    <origin xyz="0 0 -0.1" rpy="3.141593 0 0"/>
  </joint>
  <link name="tool0"/>
</robot>
