<?xml version="1.0"?>
<robot name="small">
  <link name="base">
    <collision><origin xyz="0 0 0.1" rpy="0 0 0"/><geometry><box size="0.2 0.2 0.2"/></geometry></collision>
  </link>
  <link name="upper">
    <collision><geometry><cylinder radius="0.05" length="0.3"/></geometry></collision>
    <collision><origin xyz="0 0 0.3"/><geometry><sphere radius="0.06"/></geometry></collision>
  </link>
  <link name="fore">
    <collision><geometry><capsule radius="0.04" length="0.25"/></geometry></collision>
  </link>
  <link name="hand">
    <collision><geometry><mesh filename="package://small/meshes/hand.stl" scale="1 1 1"/></geometry></collision>
  </link>
  <link name="finger"/>
  <link name="finger2"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.2" rpy="0 0 1.57"/><axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" velocity="2" effort="10"/>
  </joint>
  <joint name="elbow" type="continuous">
    <parent link="upper"/><child link="fore"/>
    <origin xyz="0 0 0.3"/><axis xyz="1 0 0"/><limit velocity="3"/>
  </joint>
  <joint name="wrist" type="fixed"><parent link="fore"/><child link="hand"/></joint>
  <joint name="slide" type="prismatic">
    <parent link="hand"/><child link="finger"/><axis xyz="0 0 1"/>
    <limit lower="0" upper="0.02" velocity="0.1"/>
  </joint>
  <joint name="slide2" type="prismatic">
    <parent link="hand"/><child link="finger2"/><axis xyz="0 0 -1"/>
    <limit lower="0" upper="0.02" velocity="0.1"/><mimic joint="slide" multiplier="1" offset="0"/>
  </joint>
</robot>
