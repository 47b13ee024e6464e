<?xml version="1.0"?>
<!-- Mitsubishi PA10 with an added pitch joint and tool: the 8-joint arm of
     "Acceleration-Level Obstacle Avoidance of Redundant Manipulators" (IEEE Access 2019).
     Kinematics: the 7-joint PA10 (shoulder origin, upper arm 0.45 m, forearm 0.50 m) with
     link 7 extended to 0.28 m, plus joint 8 and a 0.2 m tool; standard DH
     A_i = Rz(theta_i + offset_i) Tz(d_i) Tx(a_i) Rx(alpha_i). Joint i's origin is the fixed
     part Tz(d) Tx(a) Rx(alpha) of A_{i-1}; joint 8 adds its +pi/2 offset as Rz(pi/2), so its
     origin rotation is Rx(pi/2) Rz(pi/2) = rpy (pi/2, -pi/2, 0). The tip is Tx(0.2) after joint 8.
     Limits: the paper's Table 1. URDF 1.0 has no acceleration limit and no home pose: they are
     given by the aloa:acceleration_limit and aloa:home extension elements (ignored by other
     URDF parsers). Home is the paper's initial state q0. -->
<robot name="pa10_tool" xmlns:aloa="urn:aloa">
  <material name="grey"><color rgba="0.6 0.6 0.6 1"/></material>
  <!-- The origin is the shoulder, where joint axes 1 and 2 meet. The 0.315 m base column
       stands below it; it never moves and takes no part in the distances. -->
  <link name="base_link"/>
  <link name="base_column">
    <visual><origin xyz="0 0 -0.1575"/><geometry><cylinder radius="0.08" length="0.315"/></geometry><material name="grey"/></visual>
  </link>
  <joint name="base_column_joint" type="fixed"><parent link="base_link"/><child link="base_column"/></joint>
  <link name="link1"/>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/><child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.3777" upper="3.3777" velocity="1.0" effort="100"/>
    <aloa:acceleration_limit value="0.3"/>
    <aloa:home position="0.0"/>
  </joint>
  <link name="link2"/>
  <joint name="joint2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0.0 0 0.0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7639" upper="1.7639" velocity="1.0" effort="100"/>
    <aloa:acceleration_limit value="0.3"/>
    <aloa:home position="-0.7853981633974483"/>
  </joint>
  <link name="link3"/>
  <joint name="joint3" type="revolute">
    <parent link="link2"/><child link="link3"/>
    <origin xyz="0.0 0 0.0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.3777" upper="3.3777" velocity="2.0" effort="100"/>
    <aloa:acceleration_limit value="0.3"/>
    <aloa:home position="0.0"/>
  </joint>
  <link name="link4"/>
  <joint name="joint4" type="revolute">
    <parent link="link3"/><child link="link4"/>
    <origin xyz="0.0 0 0.45" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6834" upper="2.6834" velocity="2.0" effort="100"/>
    <aloa:acceleration_limit value="0.3"/>
    <aloa:home position="1.5707963267948966"/>
  </joint>
  <link name="link5"/>
  <joint name="joint5" type="revolute">
    <parent link="link4"/><child link="link5"/>
    <origin xyz="0.0 0 0.0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-5.0666" upper="5.0666" velocity="6.283185307179586" effort="100"/>
    <aloa:acceleration_limit value="0.3"/>
    <aloa:home position="0.0"/>
  </joint>
  <link name="link6"/>
  <joint name="joint6" type="revolute">
    <parent link="link5"/><child link="link6"/>
    <origin xyz="0.0 0 0.5" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.3777" upper="3.3777" velocity="6.283185307179586" effort="100"/>
    <aloa:acceleration_limit value="0.3"/>
    <aloa:home position="-0.7853981633974483"/>
  </joint>
  <link name="link7"/>
  <joint name="joint7" type="revolute">
    <parent link="link6"/><child link="link7"/>
    <origin xyz="0.0 0 0.0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.7555" upper="6.7555" velocity="6.283185307179586" effort="100"/>
    <aloa:acceleration_limit value="0.3"/>
    <aloa:home position="0.0"/>
  </joint>
  <link name="link8"/>
  <joint name="joint8" type="revolute">
    <parent link="link7"/><child link="link8"/>
    <origin xyz="0.0 0 0.28" rpy="1.5707963267948966 -1.5707963267948966 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.7555" upper="6.7555" velocity="6.283185307179586" effort="100"/>
    <aloa:acceleration_limit value="0.3"/>
    <aloa:home position="-0.7853981633974483"/>
  </joint>
  <link name="tool_tip"/>
  <joint name="tool_tip_joint" type="fixed">
    <parent link="link8"/><child link="tool_tip"/>
    <origin xyz="0.2 0 0" rpy="0 0 0"/>
  </joint>
</robot>
