<?xml version="1.0"?>
<!--
  A one-joint knee exoskeleton for exoctl's examples and tests (written for exoctl, MIT/Apache-2.0
  like the project). The thigh cuff is the base (strapped to a thigh held still); the knee joint
  turns the shank about the y axis (flexion negative); the foot plate is fixed at the ankle, so
  URDF readers fold it into the shank. Masses lump the exoskeleton's shank bar with a human shank
  and foot of a 70 kg adult (De Leva 1996: shank 4.3 %, foot 1.4 % of body mass, centre of mass
  at 44 % of the 0.43 m shank); inertias about each centre of mass. Gravity is -z.
-->
<robot name="knee_exo">
  <link name="thigh_cuff">
    <inertial>
      <origin xyz="0 0 0.15" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.002"/>
    </inertial>
  </link>
  <joint name="knee" type="revolute">
    <parent link="thigh_cuff"/>
    <child link="shank"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.1" upper="0.05" effort="60" velocity="6.0"/>
  </joint>
  <link name="shank">
    <inertial>
      <origin xyz="0 0 -0.19" rpy="0 0 0"/>
      <mass value="3.8"/>
      <inertia ixx="0.045" ixy="0" ixz="0" iyy="0.045" iyz="0" izz="0.004"/>
    </inertial>
  </link>
  <joint name="ankle_plate" type="fixed">
    <parent link="shank"/>
    <child link="foot"/>
    <origin xyz="0 0 -0.43" rpy="0 0 0"/>
  </joint>
  <link name="foot">
    <inertial>
      <origin xyz="0.05 0 -0.03" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.004"/>
    </inertial>
  </link>
</robot>
