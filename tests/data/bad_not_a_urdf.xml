<?xml version="1.0"?>
<!-- An SDF world, not a URDF: the root element is <sdf>. -->
<sdf version="1.9">
  <model name="two_link_arm">
    <link name="base_link"/>
    <link name="link_1">
      <pose>0 0 0.2 0 0 0</pose>
    </link>
    <joint name="joint_1" type="revolute">
      <parent>base_link</parent>
      <child>link_1</child>
      <axis>
        <xyz>0 0 1</xyz>
        <limit><lower>-3.14</lower><upper>3.14</upper></limit>
      </axis>
    </joint>
  </model>
</sdf>
