<?xml version="1.0"?>
<!--
  Universal Robots UR10 (CB3) for pintwin, written from the published DH parameters
  (d1 0.1273, a2 -0.612, a3 -0.5723, d4 0.163941, d5 0.1157, d6 0.0922 m;
  alpha = [pi/2, 0, 0, pi/2, -pi/2, 0]), link masses, joint limits; no meshes.

  Frames
  - world: Z up; base_link is the world frame (the robot base at the origin, fixed).
    base_link is the controller's base frame (the DH frame 0), so poses here are the
    poses the UR controller reports; at q = 0 the arm stretches along -X.
  - Each joint origin is Tx(a_{i-1}) Rx(alpha_{i-1}) Tz(d_i) of the standard DH chain and
    every revolute axis is the local +Z, so the frame of link i is DH frame i after the
    rotation by q_i; wrist_3_link is DH frame 6 (the flange face, +Z out of the flange).
    pintwin-kinematics reads d, a and alpha back from these origins (one source of truth).
  - flange: the tool flange, coincident with wrist_3_link.
  - gripper: a box 0.08 x 0.06 x 0.12 m on the flange, 0.8 kg.
  - tool: 0.15 m from the flange along the flange axis (gripper plus socket body), rotated
    by pi about X, so identity world_from_tool means the tool points down: the tool's +Z is
    world up and the socket's pins hang along the tool's -Z.

  Masses are the published ones (7.778, 12.93, 3.87, 1.96, 1.96, 0.202 kg); the base mass
  (4.0 kg) is not in the published list and is an estimate. Centres of mass and inertias are
  ESTIMATES: each link is taken as one solid cylinder sized to the real link (the main tube
  for the arm links, the housing of the next motor for the wrist links) with its published
  mass, I_axial = m r^2 / 2, I_transverse = m (3 r^2 + L^2) / 12, placed with the
  inertial origin's rpy. The gripper is a solid box.

  Collision shapes are capsules, cylinders and boxes sized to the real links. A capsule's
  length is the cylindrical part between the two hemisphere centres, along its local Z.
  Position limits +-2 pi; speeds 120 deg/s (base, shoulder) and 180 deg/s (others);
  efforts 330, 330, 150, 56, 56, 56 N m.
-->
<robot name="ur10">
  <material name="ur_blue"><color rgba="0.35 0.55 0.75 1.0"/></material>
  <material name="ur_grey"><color rgba="0.75 0.75 0.75 1.0"/></material>
  <material name="gripper_dark"><color rgba="0.2 0.2 0.2 1.0"/></material>

  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.011725" ixy="0" ixz="0" iyy="0.011725" iyz="0" izz="0.01805"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <geometry><cylinder radius="0.095" length="0.09"/></geometry>
      <material name="ur_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <geometry><cylinder radius="0.095" length="0.09"/></geometry>
    </collision>
  </link>

  <!-- shoulder: the shoulder-lift motor housing, along the shoulder-lift axis (-Y here) -->
  <link name="shoulder_link">
    <inertial>
      <origin xyz="0 -0.04 0" rpy="1.5707963267948966 0 0"/>
      <mass value="7.778"/>
      <inertia ixx="0.0275309" ixy="0" ixz="0" iyy="0.0275309" iyz="0" izz="0.0218756"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.04 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.075" length="0.16"/></geometry>
      <material name="ur_blue"/>
    </visual>
    <collision>
      <origin xyz="0 -0.04 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.075" length="0.16"/></geometry>
    </collision>
  </link>

  <!-- upper arm: a tube along -X at 0.176 m along the joint axis, and the elbow motor housing -->
  <link name="upper_arm_link">
    <inertial>
      <origin xyz="-0.306 0 0.176" rpy="0 1.5707963267948966 0"/>
      <mass value="12.93"/>
      <inertia ixx="0.415208" ixy="0" ixz="0" iyy="0.415208" iyz="0" izz="0.023274"/>
    </inertial>
    <visual>
      <origin xyz="-0.306 0 0.176" rpy="0 1.5707963267948966 0"/>
      <geometry><capsule radius="0.06" length="0.612"/></geometry>
      <material name="ur_grey"/>
    </visual>
    <visual>
      <origin xyz="-0.612 0 0.11" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.13"/></geometry>
      <material name="ur_blue"/>
    </visual>
    <collision>
      <origin xyz="-0.306 0 0.176" rpy="0 1.5707963267948966 0"/>
      <geometry><capsule radius="0.06" length="0.612"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.612 0 0.11" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.13"/></geometry>
    </collision>
  </link>

  <!-- forearm: a tube along -X at 0.049 m along the joint axis, and the wrist-1 motor housing -->
  <link name="forearm_link">
    <inertial>
      <origin xyz="-0.28615 0 0.049" rpy="0 1.5707963267948966 0"/>
      <mass value="3.87"/>
      <inertia ixx="0.108046" ixy="0" ixz="0" iyy="0.108046" iyz="0" izz="0.0048375"/>
    </inertial>
    <visual>
      <origin xyz="-0.28615 0 0.049" rpy="0 1.5707963267948966 0"/>
      <geometry><capsule radius="0.05" length="0.5723"/></geometry>
      <material name="ur_grey"/>
    </visual>
    <visual>
      <origin xyz="-0.5723 0 0.06" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.12"/></geometry>
      <material name="ur_blue"/>
    </visual>
    <collision>
      <origin xyz="-0.28615 0 0.049" rpy="0 1.5707963267948966 0"/>
      <geometry><capsule radius="0.05" length="0.5723"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.5723 0 0.06" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.12"/></geometry>
    </collision>
  </link>

  <!-- wrist 1: the wrist-2 motor housing, along the wrist-2 axis (-Y here) -->
  <link name="wrist_1_link">
    <inertial>
      <origin xyz="0 -0.0115 0" rpy="1.5707963267948966 0 0"/>
      <mass value="1.96"/>
      <inertia ixx="0.00331828" ixy="0" ixz="0" iyy="0.00331828" iyz="0" izz="0.00216482"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.0115 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.047" length="0.117"/></geometry>
      <material name="ur_blue"/>
    </visual>
    <collision>
      <origin xyz="0 -0.0115 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.047" length="0.117"/></geometry>
    </collision>
  </link>

  <!-- wrist 2: the wrist-3 motor housing, along the wrist-3 axis (+Y here) -->
  <link name="wrist_2_link">
    <inertial>
      <origin xyz="0 0.0125 0" rpy="1.5707963267948966 0 0"/>
      <mass value="1.96"/>
      <inertia ixx="0.00339537" ixy="0" ixz="0" iyy="0.00339537" iyz="0" izz="0.00216482"/>
    </inertial>
    <visual>
      <origin xyz="0 0.0125 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.047" length="0.119"/></geometry>
      <material name="ur_blue"/>
    </visual>
    <collision>
      <origin xyz="0 0.0125 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.047" length="0.119"/></geometry>
    </collision>
  </link>

  <!-- wrist 3: the rotating flange cap; its frame is the flange face, +Z out -->
  <link name="wrist_3_link">
    <inertial>
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <mass value="0.202"/>
      <inertia ixx="0.000108996" ixy="0" ixz="0" iyy="0.000108996" iyz="0" izz="0.000204525"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.02"/></geometry>
      <material name="ur_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.02"/></geometry>
    </collision>
  </link>

  <!-- the tool flange (ISO 9409-1-50-4-M6 on the real arm): a frame, no mass -->
  <link name="flange"/>

  <link name="gripper">
    <inertial>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.0012" ixy="0" ixz="0" iyy="0.00138667" iyz="0" izz="0.000666667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <geometry><box size="0.08 0.06 0.12"/></geometry>
      <material name="gripper_dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <geometry><box size="0.08 0.06 0.12"/></geometry>
    </collision>
  </link>

  <!-- the tool frame: the held socket's reference point, no mass -->
  <link name="tool"/>

  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0.1273" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="330" velocity="2.0943951023931953"/>
  </joint>

  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="330" velocity="2.0943951023931953"/>
  </joint>

  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="-0.612 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.141592653589793"/>
  </joint>

  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="-0.5723 0 0.163941" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="56" velocity="3.141592653589793"/>
  </joint>

  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 -0.1157 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="56" velocity="3.141592653589793"/>
  </joint>

  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0.0922 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="56" velocity="3.141592653589793"/>
  </joint>

  <joint name="flange_joint" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="flange"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <joint name="gripper_joint" type="fixed">
    <parent link="flange"/>
    <child link="gripper"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <joint name="tool_joint" type="fixed">
    <parent link="gripper"/>
    <child link="tool"/>
    <origin xyz="0 0 0.15" rpy="3.141592653589793 0 0"/>
  </joint>
</robot>
