<?xml version="1.0"?>
<!--
  The one-joint HPEA arm of Rouzbeh, Bone, Ashby, "High-performance hybrid pneumatic-electric
  actuator" (the seed paper, /work/shared/seed/hpea-paper.txt), as a URDF whose reflected mass
  at the impact point equals the paper's eq. 30 for the pneumatic and hybrid actuators:

    M_r = (I_actuator + I_link) / d_i^2 = (0.018 + 0.068) / 0.7^2 = 0.17551 kg   (Table 2: 0.18)

  Sources of every number:
  - I_link = 0.068 kg m^2, the link's moment of inertia about the joint axis: Table 2.
  - I_actuator = 0.018 kg m^2, the pneumatic actuator's inertia at the output: Table 1 (the
    value hpea-impact's `pneumatic.actuator_inertia_kg_m2` defaults to).
  - d_i = 0.7 m, impact point to joint axis: Table 2.
  - The joint range: the 152 mm stroke over the 31.5 mm pinion pitch radius (section II),
    +/- 0.076/0.0315 = +/- 2.4127 rad about 90 deg (theta = 0 points down).
  - effort 40 N m: the design target for the continuous output torque (section II).
  Choices the paper leaves open, documented here:
  - Centres of mass on the joint axis: section II adds a counterweight that balances the
    link's gravity torque. The masses then do not enter eq. 30 (only the inertias about the
    axis do); the paper does not state them. The link's mass 0.416 kg is that of a uniform
    0.7 m rod with 0.068 kg m^2 about its end (3 I / L^2), for illustration only; the
    actuator's rotating parts are given no mass of their own (their inertia is stated).
  - Transverse moments (ixx, izz) are small illustrative values that keep the tensors
    physical; rotation about the y axis never involves them.
  - velocity 3 rad/s: not in the paper (URDF requires the attribute); unused here.
  Geometry: the joint axis is y, the link hangs along -z at theta = 0; the impact point is the
  frame `impact_point` (0, 0, -0.7) on `arm`. At theta = pi/2 the arm points along -x and the
  impact point moves along +z.
-->
<robot name="hpea-paper-arm">
  <link name="base_link"/>
  <link name="hpea_output">
    <!-- The actuator's inertia at the output, I_actuator (Table 1). -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0.009" ixy="0" ixz="0" iyy="0.018" iyz="0" izz="0.009"/>
    </inertial>
  </link>
  <joint name="hpea_joint" type="revolute">
    <parent link="base_link"/>
    <child link="hpea_output"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.8419021" upper="3.9834947" effort="40" velocity="3"/>
  </joint>
  <link name="arm">
    <!-- The link, I_link = 0.068 kg m^2 about the axis (Table 2); COM on the axis. -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.416"/>
      <inertia ixx="0.068" ixy="0" ixz="0" iyy="0.068" iyz="0" izz="0.001"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.35" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.7"/></geometry>
    </collision>
  </link>
  <joint name="output_to_arm" type="fixed">
    <parent link="hpea_output"/>
    <child link="arm"/>
  </joint>
  <link name="impact_point"/>
  <joint name="arm_to_impact_point" type="fixed">
    <parent link="arm"/>
    <child link="impact_point"/>
    <origin xyz="0 0 -0.7" rpy="0 0 0"/>
  </joint>
</robot>
