<?xml version="1.0"?>
<!--
  ABB YuMi (IRB 14000) with two Inspire-Robotics dexterous hands: the built-in robot of signmotion.

  Kinematic figures (joint names, origins, axes, position and velocity limits) are copied from
  shared/reference/yumi_with_inspire_hands.urdf. Everything else is authored for signmotion:
  - collision geometry: YuMi's collision meshes (meshes/yumi_description, the "coarse" meshes the
    reference's <collision> elements name; BSD 2-clause, see its LICENSE) and, for the hands, the
    convex hull of each Inspire link mesh of the reference (meshes/inspire_hand_hulls, derived by
    crates/core/examples/derive_hand_hulls.rs). signmotion fits proxies (capsules, boxes) to them
    for the optimiser and decides feasibility on the meshes themselves;
  - no inertials, transmissions or Gazebo tags (signmotion does kinematics only);
  - the Inspire hand's couplings as <mimic> (the reference has 12 free joints per hand; the real hand
    has 6 actuators). Multipliers (also documented in robot.toml):
      finger distal (linkNN, LinkNN) = 1.06 x proximal (linkN):  proximal -1.6..0 maps to -1.696..0,
        inside the distal limit -1.7..0 (published models of this hand use about 1.05-1.13);
      thumb: link51 (bend, actuated, 0..0.4) drives link52 = -1.0 x (0..-0.4, its full range) and
        link53 = -1.1 x (0..-0.44, inside -1..0); bending then moves the thumb tip across the palm;
      link5 is the thumb rotation (actuated, -1..0.3; -1 swings the thumb in front of the palm).
  - Finger identity, from the geometry: in both hands link1/Link1 is the INDEX finger (its base is next
    to the thumb's base), link2 middle, link3 ring, link4 little.
  The base frame of all poses in signmotion is yumi_base_link; the reference's world sits 0.1 m below.
  The file uses no xacro; its package:// meshes are compiled into the binary (robot/mod.rs).
-->
<robot name="yumi_inspire">
  <link name="world"></link>
  <joint name="world_joint" type="fixed">
    <parent link="world"/>
    <child link="yumi_base_link"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
  </joint>
  <link name="yumi_base_link"></link>
  <joint name="yumi_base_link_to_body" type="fixed">
    <parent link="yumi_base_link"/>
    <child link="yumi_body"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="yumi_body">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://yumi_description/meshes/coarse/body.stl"/></geometry>
    </collision>
  </link>

  <!-- LEFT ARM: joints in chain order 1, 2, 7, 3, 4, 5, 6; link i+1 follows joint in that order. -->
  <joint name="yumi_joint_1_l" type="revolute">
    <parent link="yumi_body"/>
    <child link="yumi_link_1_l"/>
    <origin xyz="0.05355 0.07250 0.41492" rpy="0.9781 -0.5716 2.3180"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.94087978961" upper="2.94087978961" effort="300" velocity="3.14159265359"/>
  </joint>
  <link name="yumi_link_1_l">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://yumi_description/meshes/coarse/link_1.stl"/></geometry>
    </collision>
  </link>
  <joint name="yumi_joint_2_l" type="revolute">
    <parent link="yumi_link_1_l"/>
    <child link="yumi_link_2_l"/>
    <origin xyz="0.03 0.0 0.1" rpy="1.57079632679 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.50454747661" upper="0.759218224618" effort="300" velocity="3.14159265359"/>
  </joint>
  <link name="yumi_link_2_l">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://yumi_description/meshes/coarse/link_2.stl"/></geometry>
    </collision>
  </link>
  <joint name="yumi_joint_7_l" type="revolute">
    <parent link="yumi_link_2_l"/>
    <child link="yumi_link_3_l"/>
    <origin xyz="-0.03 0.17283 0.0" rpy="-1.57079632679 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.94087978961" upper="2.94087978961" effort="300" velocity="3.14159265359"/>
  </joint>
  <link name="yumi_link_3_l">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://yumi_description/meshes/coarse/link_3.stl"/></geometry>
    </collision>
  </link>
  <joint name="yumi_joint_3_l" type="revolute">
    <parent link="yumi_link_3_l"/>
    <child link="yumi_link_4_l"/>
    <origin xyz="-0.04188 0.0 0.07873" rpy="1.57079632679 -1.57079632679 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.15548162621" upper="1.3962634016" effort="300" velocity="3.14159265359"/>
  </joint>
  <link name="yumi_link_4_l">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://yumi_description/meshes/coarse/link_4.stl"/></geometry>
    </collision>
  </link>
  <joint name="yumi_joint_4_l" type="revolute">
    <parent link="yumi_link_4_l"/>
    <child link="yumi_link_5_l"/>
    <origin xyz="0.0405 0.16461 0.0" rpy="-1.57079632679 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-5.06145483078" upper="5.06145483078" effort="300" velocity="6.98131700798"/>
  </joint>
  <link name="yumi_link_5_l">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://yumi_description/meshes/coarse/link_5.stl"/></geometry>
    </collision>
  </link>
  <joint name="yumi_joint_5_l" type="revolute">
    <parent link="yumi_link_5_l"/>
    <child link="yumi_link_6_l"/>
    <origin xyz="-0.027 0 0.10039" rpy="1.57079632679 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.53588974176" upper="2.40855436775" effort="300" velocity="6.98131700798"/>
  </joint>
  <link name="yumi_link_6_l">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://yumi_description/meshes/coarse/link_6.stl"/></geometry>
    </collision>
  </link>
  <joint name="yumi_joint_6_l" type="revolute">
    <parent link="yumi_link_6_l"/>
    <child link="yumi_link_7_l"/>
    <origin xyz="0.027 0.029 0.0" rpy="-1.57079632679 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.99680398707" upper="3.99680398707" effort="300" velocity="6.98131700798"/>
  </joint>
  <!-- flange and hand adapter (diameter 55.8 mm) -->
  <link name="yumi_link_7_l">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://yumi_description/meshes/coarse/link_7.stl"/></geometry>
    </collision>
  </link>

  <!-- RIGHT ARM: joints in chain order 1, 2, 7, 3, 4, 5, 6; link i+1 follows joint in that order. -->
  <joint name="yumi_joint_1_r" type="revolute">
    <parent link="yumi_body"/>
    <child link="yumi_link_1_r"/>
    <origin xyz="0.05355 -0.0725 0.41492" rpy="-0.9795 -0.5682 -2.3155"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.94087978961" upper="2.94087978961" effort="300" velocity="3.14159265359"/>
  </joint>
  <link name="yumi_link_1_r">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://yumi_description/meshes/coarse/link_1.stl"/></geometry>
    </collision>
  </link>
  <joint name="yumi_joint_2_r" type="revolute">
    <parent link="yumi_link_1_r"/>
    <child link="yumi_link_2_r"/>
    <origin xyz="0.03 0.0 0.1" rpy="1.57079632679 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.50454747661" upper="0.759218224618" effort="300" velocity="3.14159265359"/>
  </joint>
  <link name="yumi_link_2_r">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://yumi_description/meshes/coarse/link_2.stl"/></geometry>
    </collision>
  </link>
  <joint name="yumi_joint_7_r" type="revolute">
    <parent link="yumi_link_2_r"/>
    <child link="yumi_link_3_r"/>
    <origin xyz="-0.03 0.17283 0.0" rpy="-1.57079632679 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.94087978961" upper="2.94087978961" effort="300" velocity="3.14159265359"/>
  </joint>
  <link name="yumi_link_3_r">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://yumi_description/meshes/coarse/link_3.stl"/></geometry>
    </collision>
  </link>
  <joint name="yumi_joint_3_r" type="revolute">
    <parent link="yumi_link_3_r"/>
    <child link="yumi_link_4_r"/>
    <origin xyz="-0.04188 0.0 0.07873" rpy="1.57079632679 -1.57079632679 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.15548162621" upper="1.3962634016" effort="300" velocity="3.14159265359"/>
  </joint>
  <link name="yumi_link_4_r">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://yumi_description/meshes/coarse/link_4.stl"/></geometry>
    </collision>
  </link>
  <joint name="yumi_joint_4_r" type="revolute">
    <parent link="yumi_link_4_r"/>
    <child link="yumi_link_5_r"/>
    <origin xyz="0.0405 0.16461 0.0" rpy="-1.57079632679 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-5.06145483078" upper="5.06145483078" effort="300" velocity="6.98131700798"/>
  </joint>
  <link name="yumi_link_5_r">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://yumi_description/meshes/coarse/link_5.stl"/></geometry>
    </collision>
  </link>
  <joint name="yumi_joint_5_r" type="revolute">
    <parent link="yumi_link_5_r"/>
    <child link="yumi_link_6_r"/>
    <origin xyz="-0.027 0 0.10039" rpy="1.57079632679 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.53588974176" upper="2.40855436775" effort="300" velocity="6.98131700798"/>
  </joint>
  <link name="yumi_link_6_r">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://yumi_description/meshes/coarse/link_6.stl"/></geometry>
    </collision>
  </link>
  <joint name="yumi_joint_6_r" type="revolute">
    <parent link="yumi_link_6_r"/>
    <child link="yumi_link_7_r"/>
    <origin xyz="0.027 0.029 0.0" rpy="-1.57079632679 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.99680398707" upper="3.99680398707" effort="300" velocity="6.98131700798"/>
  </joint>
  <!-- flange and hand adapter (diameter 55.8 mm) -->
  <link name="yumi_link_7_r">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://yumi_description/meshes/coarse/link_7.stl"/></geometry>
    </collision>
  </link>

  <!-- LEFT HAND (Inspire). Actuated: link4 little, link3 ring, link2 middle, link1 index, link51 thumb bend, link5 thumb rotation. -->
  <joint name="yumi_link_7_l_joint" type="fixed">
    <parent link="yumi_link_7_l"/>
    <child link="left_hand_base"/>
    <origin xyz="0 0 0" rpy="0 0 3.1415"/>
  </joint>
  <link name="left_hand_base"></link>
  <joint name="link111_shift" type="fixed">
    <parent link="left_hand_base"/>
    <child link="link111"/>
    <origin xyz="-0.00850 -0.0190 0.0404" rpy="3.1415 0 -1.5707"/>
  </joint>
  <!-- Palm. -->
  <link name="link111">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://inspire_hand_hulls/left/link111.stl"/></geometry>
    </collision>
  </link>
  <!-- index finger, proximal (actuated) -->
  <joint name="link1" type="revolute">
    <parent link="link111"/>
    <child link="link1"/>
    <origin xyz="0.0068852 -0.0077547 -0.08206" rpy="-1.4604 1.2485 -1.466"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.6" upper="0" effort="1" velocity="1"/>
  </joint>
  <link name="link1">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://inspire_hand_hulls/left/link1.stl"/></geometry>
    </collision>
  </link>
  <!-- index finger, distal: 1.06 x proximal -->
  <joint name="link11" type="revolute">
    <parent link="link1"/>
    <child link="link11"/>
    <origin xyz="0.032132 0 0" rpy="-5.2101E-10 -2.8366E-11 -0.05439"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7" upper="0" effort="1" velocity="1"/>
    <mimic joint="link1" multiplier="1.06" offset="0"/>
  </joint>
  <link name="link11">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://inspire_hand_hulls/left/link11.stl"/></geometry>
    </collision>
  </link>
  <!-- middle finger, proximal (actuated) -->
  <joint name="link2" type="revolute">
    <parent link="link111"/>
    <child link="link2"/>
    <origin xyz="-0.012436 -0.0077547 -0.082423" rpy="-1.5708 1.4093 -1.5708"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.6" upper="0" effort="1" velocity="1"/>
  </joint>
  <link name="link2">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://inspire_hand_hulls/left/link2.stl"/></geometry>
    </collision>
  </link>
  <!-- middle finger, distal: 1.06 x proximal -->
  <joint name="link22" type="revolute">
    <parent link="link2"/>
    <child link="link22"/>
    <origin xyz="0.032132 0 0" rpy="-5.0853E-10 -1.1686E-10 -0.22588"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7" upper="0" effort="1" velocity="1"/>
    <mimic joint="link2" multiplier="1.06" offset="0"/>
  </joint>
  <link name="link22">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://inspire_hand_hulls/left/link22.stl"/></geometry>
    </collision>
  </link>
  <!-- ring finger, proximal (actuated) -->
  <joint name="link3" type="revolute">
    <parent link="link111"/>
    <child link="link3"/>
    <origin xyz="-0.031665 -0.0077547 -0.08192" rpy="-1.9857 1.4406 -1.9826"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.6" upper="0" effort="1" velocity="1"/>
  </joint>
  <link name="link3">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://inspire_hand_hulls/left/link3.stl"/></geometry>
    </collision>
  </link>
  <!-- ring finger, distal: 1.06 x proximal -->
  <joint name="link33" type="revolute">
    <parent link="link3"/>
    <child link="link33"/>
    <origin xyz="0.032132 0 0" rpy="-5.0314E-10 -1.3824E-10 -0.26815"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7" upper="0" effort="1" velocity="1"/>
    <mimic joint="link3" multiplier="1.06" offset="0"/>
  </joint>
  <link name="link33">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://inspire_hand_hulls/left/link33.stl"/></geometry>
    </collision>
  </link>
  <!-- little finger, proximal (actuated) -->
  <joint name="link4" type="revolute">
    <parent link="link111"/>
    <child link="link4"/>
    <origin xyz="-0.050841 -0.0077547 -0.08041" rpy="-2.0186 1.327 -2.007"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.6" upper="0" effort="1" velocity="1"/>
  </joint>
  <link name="link4">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://inspire_hand_hulls/left/link4.stl"/></geometry>
    </collision>
  </link>
  <!-- little finger, distal: 1.06 x proximal -->
  <joint name="link44" type="revolute">
    <parent link="link4"/>
    <child link="link44"/>
    <origin xyz="0.032132 0 0" rpy="-5.1334E-10 -9.3483E-11 -0.18013"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7" upper="0" effort="1" velocity="1"/>
    <mimic joint="link4" multiplier="1.06" offset="0"/>
  </joint>
  <link name="link44">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://inspire_hand_hulls/left/link44.stl"/></geometry>
    </collision>
  </link>
  <!-- thumb rotation (actuated) -->
  <joint name="link5" type="revolute">
    <parent link="link111"/>
    <child link="link5"/>
    <origin xyz="0.0010638 -0.025 -0.0059231" rpy="-1.5708 -2.455E-15 2.3555"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.0" upper="0.3" effort="1" velocity="1"/>
  </joint>
  <link name="link5">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://inspire_hand_hulls/left/link5.stl"/></geometry>
    </collision>
  </link>
  <!-- thumb bend (actuated) -->
  <joint name="link51" type="revolute">
    <parent link="link5"/>
    <child link="link51"/>
    <origin xyz="-0.0115 -0.00075 0" rpy="-1.4988E-15 -5.5511E-17 1.8988"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0" upper="0.4" effort="1" velocity="1"/>
  </joint>
  <link name="link51">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://inspire_hand_hulls/left/link51.stl"/></geometry>
    </collision>
  </link>
  <!-- thumb middle: -1.0 x thumb bend -->
  <joint name="link52" type="revolute">
    <parent link="link51"/>
    <child link="link52"/>
    <origin xyz="0.056001 0 0" rpy="-1.3323E-15 -2.7756E-17 -3.0416"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.4" upper="0" effort="1" velocity="1"/>
    <mimic joint="link51" multiplier="-1.0" offset="0"/>
  </joint>
  <link name="link52">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://inspire_hand_hulls/left/link52.stl"/></geometry>
    </collision>
  </link>
  <!-- thumb tip: -1.1 x thumb bend -->
  <joint name="link53" type="revolute">
    <parent link="link52"/>
    <child link="link53"/>
    <origin xyz="-0.022653 0 0" rpy="1.2712E-14 -9.7145E-17 2.856"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="0" effort="1" velocity="1"/>
    <mimic joint="link51" multiplier="-1.1" offset="0"/>
  </joint>
  <link name="link53">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://inspire_hand_hulls/left/link53.stl"/></geometry>
    </collision>
  </link>

  <!-- RIGHT HAND (Inspire). Actuated: Link4 little, Link3 ring, Link2 middle, Link1 index, Link51 thumb bend, Link5 thumb rotation. -->
  <joint name="yumi_link_7_r_joint" type="fixed">
    <parent link="yumi_link_7_r"/>
    <child link="right_hand_base"/>
    <origin xyz="0 0 0" rpy="0 0 3.1415"/>
  </joint>
  <link name="right_hand_base"></link>
  <joint name="Link111_shift" type="fixed">
    <parent link="right_hand_base"/>
    <child link="Link111"/>
    <origin xyz="-0.00850 0.0180 0.0404" rpy="1.5707 -1.5707 0"/>
  </joint>
  <!-- Palm. -->
  <link name="Link111">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://inspire_hand_hulls/right/Link111.stl"/></geometry>
    </collision>
  </link>
  <!-- index finger, proximal (actuated) -->
  <joint name="Link1" type="revolute">
    <parent link="Link111"/>
    <child link="Link1"/>
    <origin xyz="0.08225 -0.0077547 -0.0040172" rpy="5.2178E-10 -6.245E-17 -0.14966"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.6" upper="0" effort="1" velocity="1"/>
  </joint>
  <link name="Link1">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://inspire_hand_hulls/right/Link1.stl"/></geometry>
    </collision>
  </link>
  <!-- index finger, distal: 1.06 x proximal -->
  <joint name="Link11" type="revolute">
    <parent link="Link1"/>
    <child link="Link11"/>
    <origin xyz="0.032132 0 0" rpy="-5.086E-10 -1.1653E-10 -0.22524"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7" upper="0" effort="1" velocity="1"/>
    <mimic joint="Link1" multiplier="1.06" offset="0"/>
  </joint>
  <link name="Link11">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://inspire_hand_hulls/right/Link11.stl"/></geometry>
    </collision>
  </link>
  <!-- middle finger, proximal (actuated) -->
  <joint name="Link2" type="revolute">
    <parent link="Link111"/>
    <child link="Link2"/>
    <origin xyz="0.081939 -0.0077547 0.015305" rpy="0.0056158 -0.034452 -0.16161"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.6" upper="0" effort="1" velocity="1"/>
  </joint>
  <link name="Link2">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://inspire_hand_hulls/right/Link2.stl"/></geometry>
    </collision>
  </link>
  <!-- middle finger, distal: 1.06 x proximal -->
  <joint name="Link22" type="revolute">
    <parent link="Link2"/>
    <child link="Link22"/>
    <origin xyz="0.032132 0 0" rpy="-5.0853E-10 -1.1686E-10 -0.22588"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7" upper="0" effort="1" velocity="1"/>
    <mimic joint="Link2" multiplier="1.06" offset="0"/>
  </joint>
  <link name="Link22">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://inspire_hand_hulls/right/Link22.stl"/></geometry>
    </collision>
  </link>
  <!-- ring finger, proximal (actuated) -->
  <joint name="Link3" type="revolute">
    <parent link="Link111"/>
    <child link="Link3"/>
    <origin xyz="0.080765 -0.0077547 0.034505" rpy="0.010408 -0.086645 -0.11971"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.6" upper="0" effort="1" velocity="1"/>
  </joint>
  <link name="Link3">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://inspire_hand_hulls/right/Link3.stl"/></geometry>
    </collision>
  </link>
  <!-- ring finger, distal: 1.06 x proximal -->
  <joint name="Link33" type="revolute">
    <parent link="Link3"/>
    <child link="Link33"/>
    <origin xyz="0.032132 0 0" rpy="-5.0314E-10 -1.3824E-10 -0.26815"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7" upper="0" effort="1" velocity="1"/>
    <mimic joint="Link3" multiplier="1.06" offset="0"/>
  </joint>
  <link name="Link33">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://inspire_hand_hulls/right/Link33.stl"/></geometry>
    </collision>
  </link>
  <!-- little finger, proximal (actuated) -->
  <joint name="Link4" type="revolute">
    <parent link="Link111"/>
    <child link="Link4"/>
    <origin xyz="0.078587 -0.0077547 0.053617" rpy="0.022524 -0.13781 -0.16255"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.6" upper="0" effort="1" velocity="1"/>
  </joint>
  <link name="Link4">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://inspire_hand_hulls/right/Link4.stl"/></geometry>
    </collision>
  </link>
  <!-- little finger, distal: 1.06 x proximal -->
  <joint name="Link44" type="revolute">
    <parent link="Link4"/>
    <child link="Link44"/>
    <origin xyz="0.032132 0 0" rpy="-5.0686E-10 -1.2389E-10 -0.23972"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7" upper="0" effort="1" velocity="1"/>
    <mimic joint="Link4" multiplier="1.06" offset="0"/>
  </joint>
  <link name="Link44">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://inspire_hand_hulls/right/Link44.stl"/></geometry>
    </collision>
  </link>
  <!-- thumb rotation (actuated) -->
  <joint name="Link5" type="revolute">
    <parent link="Link111"/>
    <child link="Link5"/>
    <origin xyz="0.0089225 -0.022949 -0.00699" rpy="0.092365 1.1827 -1.4853"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="0.3" effort="1" velocity="1"/>
  </joint>
  <link name="Link5">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://inspire_hand_hulls/right/Link5.stl"/></geometry>
    </collision>
  </link>
  <!-- thumb bend (actuated) -->
  <joint name="Link51" type="revolute">
    <parent link="Link5"/>
    <child link="Link51"/>
    <origin xyz="0.0065 -0.0035 0.00425" rpy="3.1416 -5.2736E-16 0.96726"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0" upper="0.4" effort="1" velocity="1"/>
  </joint>
  <link name="Link51">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://inspire_hand_hulls/right/Link51.stl"/></geometry>
    </collision>
  </link>
  <!-- thumb middle: -1.0 x thumb bend -->
  <joint name="Link52" type="revolute">
    <parent link="Link51"/>
    <child link="Link52"/>
    <origin xyz="0.056001 0 0" rpy="0 -1.3878E-16 2.9661"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.4" upper="0" effort="1" velocity="1"/>
    <mimic joint="Link51" multiplier="-1.0" offset="0"/>
  </joint>
  <link name="Link52">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://inspire_hand_hulls/right/Link52.stl"/></geometry>
    </collision>
  </link>
  <!-- thumb tip: -1.1 x thumb bend -->
  <joint name="Link53" type="revolute">
    <parent link="Link52"/>
    <child link="Link53"/>
    <origin xyz="-0.022653 0 0" rpy="1.7291 -1.5708 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1" upper="0" effort="1" velocity="1"/>
    <mimic joint="Link51" multiplier="-1.1" offset="0"/>
  </joint>
  <link name="Link53">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://inspire_hand_hulls/right/Link53.stl"/></geometry>
    </collision>
  </link>
</robot>
