<?xml version="1.0" ?>
<!-- Seven-axis torque-controlled cobot (Franka-like kinematic style: every joint
     frame re-oriented with +-pi/2 rolls, axis always local z) with a parallel-jaw
     hand: two prismatic fingers (the second mimics the first) branch off the hand
     after the last arm joint; the TCP is a fixed frame on the hand. -->
<robot name="cobot7">
  <link name="world"/>
  <joint name="cobot7_world_joint" type="fixed">
    <parent link="world"/>
    <child link="cobot7_link0"/>
    <origin xyz="0 0 0.02" rpy="0 0 -1.570796"/>
  </joint>
  <link name="cobot7_link0">
    <visual>
      <geometry><cylinder radius="0.11" length="0.14"/></geometry>
      <origin xyz="0 0 0.07" rpy="0 0 0"/>
    </visual>
    <collision>
      <geometry><cylinder radius="0.11" length="0.14"/></geometry>
      <origin xyz="0 0 0.07" rpy="0 0 0"/>
    </collision>
  </link>
  <link name="cobot7_link1">
    <visual>
      <geometry><cylinder radius="0.07" length="0.28"/></geometry>
      <origin xyz="0 0 -0.17" rpy="0 0 0"/>
    </visual>
  </link>
  <joint name="cobot7_joint1" type="revolute">
    <origin xyz="0 0 0.341" rpy="0 0 0"/>
    <parent link="cobot7_link0"/>
    <child link="cobot7_link1"/>
    <axis xyz="0 0 1"/>
    <limit effort="87" lower="-2.8973" upper="2.8973" velocity="2.175"/>
    <safety_controller k_position="100.0" k_velocity="40.0" soft_lower_limit="-2.8973" soft_upper_limit="2.8973"/>
  </joint>
  <link name="cobot7_link2">
    <visual>
      <geometry><cylinder radius="0.07" length="0.12"/></geometry>
    </visual>
  </link>
  <joint name="cobot7_joint2" type="revolute">
    <origin xyz="0 0 0" rpy="-1.570796 0 0"/>
    <parent link="cobot7_link1"/>
    <child link="cobot7_link2"/>
    <axis xyz="0 0 1"/>
    <limit effort="87" lower="-1.7628" upper="1.7628" velocity="2.175"/>
  </joint>
  <link name="cobot7_link3">
    <visual>
      <geometry><cylinder radius="0.065" length="0.25"/></geometry>
      <origin xyz="0 0 -0.12" rpy="0 0 0"/>
    </visual>
  </link>
  <joint name="cobot7_joint3" type="revolute">
    <origin xyz="0 -0.322 0" rpy="1.570796 0 0"/>
    <parent link="cobot7_link2"/>
    <child link="cobot7_link3"/>
    <axis xyz="0 0 1"/>
    <limit effort="87" lower="-2.8973" upper="2.8973" velocity="2.175"/>
  </joint>
  <link name="cobot7_link4">
    <visual>
      <geometry><cylinder radius="0.065" length="0.12"/></geometry>
    </visual>
  </link>
  <!-- the elbow cannot reach zero: both limits are negative -->
  <joint name="cobot7_joint4" type="revolute">
    <origin xyz="0.0835 0 0" rpy="1.570796 0 0"/>
    <parent link="cobot7_link3"/>
    <child link="cobot7_link4"/>
    <axis xyz="0 0 1"/>
    <limit effort="87" lower="-3.0718" upper="-0.0698" velocity="2.175"/>
  </joint>
  <link name="cobot7_link5">
    <visual>
      <geometry><cylinder radius="0.06" length="0.3"/></geometry>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
    </visual>
  </link>
  <joint name="cobot7_joint5" type="revolute">
    <origin xyz="-0.0835 0.391 0" rpy="-1.570796 0 0"/>
    <parent link="cobot7_link4"/>
    <child link="cobot7_link5"/>
    <axis xyz="0 0 1"/>
    <limit effort="12" lower="-2.8973" upper="2.8973" velocity="2.61"/>
  </joint>
  <link name="cobot7_link6">
    <visual>
      <geometry><cylinder radius="0.06" length="0.1"/></geometry>
    </visual>
  </link>
  <joint name="cobot7_joint6" type="revolute">
    <origin xyz="0 0 0" rpy="1.570796 0 0"/>
    <parent link="cobot7_link5"/>
    <child link="cobot7_link6"/>
    <axis xyz="0 0 1"/>
    <limit effort="12" lower="0.2" upper="3.7525" velocity="2.61"/>
  </joint>
  <link name="cobot7_link7">
    <visual>
      <geometry><cylinder radius="0.05" length="0.08"/></geometry>
    </visual>
  </link>
  <joint name="cobot7_joint7" type="revolute">
    <origin xyz="0.09 0 0" rpy="1.570796 0 0"/>
    <parent link="cobot7_link6"/>
    <child link="cobot7_link7"/>
    <axis xyz="0 0 1"/>
    <limit effort="12" lower="-2.8973" upper="2.8973" velocity="2.61"/>
  </joint>
  <link name="cobot7_link8"/>
  <joint name="cobot7_joint8" type="fixed">
    <origin xyz="0 0 0.109" rpy="0 0 0"/>
    <parent link="cobot7_link7"/>
    <child link="cobot7_link8"/>
  </joint>
  <joint name="cobot7_hand_joint" type="fixed">
    <parent link="cobot7_link8"/>
    <child link="cobot7_hand"/>
    <origin xyz="0 0 0" rpy="0 0 -0.785398"/>
  </joint>
  <link name="cobot7_hand">
    <visual>
      <geometry><box size="0.06 0.2 0.07"/></geometry>
      <origin xyz="0 0 0.035" rpy="0 0 0"/>
    </visual>
  </link>
  <link name="cobot7_hand_tcp"/>
  <joint name="cobot7_hand_tcp_joint" type="fixed">
    <origin xyz="0 0 0.1034" rpy="0 0 0"/>
    <parent link="cobot7_hand"/>
    <child link="cobot7_hand_tcp"/>
  </joint>
  <link name="cobot7_leftfinger">
    <visual>
      <geometry><box size="0.02 0.015 0.05"/></geometry>
      <origin xyz="0 0.0075 0.025" rpy="0 0 0"/>
    </visual>
  </link>
  <link name="cobot7_rightfinger">
    <visual>
      <geometry><box size="0.02 0.015 0.05"/></geometry>
      <origin xyz="0 -0.0075 0.025" rpy="0 0 0"/>
    </visual>
  </link>
  <joint name="cobot7_finger_joint1" type="prismatic">
    <parent link="cobot7_hand"/>
    <child link="cobot7_leftfinger"/>
    <origin xyz="0 0 0.0584" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="100" lower="0.0" upper="0.04" velocity="0.2"/>
  </joint>
  <joint name="cobot7_finger_joint2" type="prismatic">
    <parent link="cobot7_hand"/>
    <child link="cobot7_rightfinger"/>
    <origin xyz="0 0 0.0584" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit effort="100" lower="0.0" upper="0.04" velocity="0.2"/>
    <mimic joint="cobot7_finger_joint1"/>
  </joint>
</robot>
