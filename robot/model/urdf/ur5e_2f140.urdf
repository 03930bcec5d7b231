<?xml version="1.0"?>
<!--
  UR5e with its built-in wrist F/T sensor and a Robotiq 2F-140-class parallel gripper.

  Arm: written for this project from UR's published DH parameters and link dynamics (as carried
  in UniversalRobots/Universal_Robots_ROS2_Description, config/ur5e/*.yaml), laid out like that
  description's ur_macro.xacro: the same link and joint names, joint origins (nominal DH values,
  no calibration residue) and inertial frames.
  Frames:
    base_link  REP-103 root (x forward).
    base       the UR controller's Base frame, the one RTDE poses are in = standard DH frame 0;
               base_link rotated pi about z.
    tool0      the UR flange frame (z out of the flange) = DH frame 6. `flange` is the ROS-I
               x-forward variant at the same point.
    ft_sensor  the built-in F/T sensor frame; on the UR5e it coincides with tool0.
  Joint limits: +-2 pi on every joint (UR's e-Series specification; the ROS description narrows
  the elbow to +-pi for planners), 180 deg/s, 150 N m (joints 1-3), 28 N m (joints 4-6).
  Collision geometry: one box per link, the axis-aligned bound (in the link frame, rounded to mm)
  of UR's collision meshes, trimmed by 1 mm where rigidly attached links would touch, and the
  base box cut to 75 mm high (see there); the visual geometry is the same box. Boxes round the
  joint housings are conservative: links one joint apart always overlap and must not be
  collision-checked against each other; other self-collisions flag real folds of the arm. Frame-only links (base_link, base, flange, tool0, ft_sensor, tcp)
  carry no inertial and no geometry: a physics importer must merge them into their parent (an
  importer that gives inertial-less links a default mass, as Bullet's own URDF loader does with
  1 kg, would add four phantom kilograms at the wrist).

  Gripper (2F-140 class: 140 mm stroke, grip force 10-125 N; modelled as two coupled prismatic
  pads):
    gripper_base  1.0 kg box 80 x 150 x 118 mm (x, y, z of tool0), CoM 60 mm out along tool0 z.
    left_pad / right_pad  0.05 kg each, contact box 22 x 8 x 38 mm (x, y = closing, z), centred
                  at the TCP height. Joint value 0 = fully open (inner faces 140 mm apart),
                  0.070 m = closed (faces touch). Each pad's joint axis points toward the centre
                  (left: -y, right: +y), so the right pad mimics the left with multiplier +1.
    tcp           FACT: 0.200 m from the flange along tool0 z, midway between the pads
                  (robot/model ur5e_kinematics.hpp kGripper2f140.tcp_z_m must match; a test checks).
  Whole gripper: 1.1 kg (10.79 N); its CoM lies 72.7 mm out along tool0 z.
-->
<robot name="ur5e_2f140">

  <!-- ============================== arm links ============================== -->
  <link name="base_link"/>

  <link name="base_link_inertia">
    <!-- UR's published link dynamics give only the base's mass; inertia of a solid cylinder
         r = 0.06 m, l = 0.05 m, as UR's description does. -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.0044333333333333" ixy="0" ixz="0" iyy="0.0044333333333333" iyz="0"
               izz="0.0072"/>
    </inertial>
    <!-- 75 mm of the 99 mm mesh height: a box round the upper arm's shoulder housing reaches
         85 mm from the shoulder axis (162.5 mm up) at its corners, where the real cylinder
         reaches 60 mm; a full-height base box would overlap it at most shoulder angles. -->
    <visual>
      <origin xyz="0 0 0.0375" rpy="0 0 0"/>
      <geometry><box size="0.151 0.151 0.075"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.0375" rpy="0 0 0"/>
      <geometry><box size="0.151 0.151 0.075"/></geometry>
    </collision>
  </link>

  <link name="shoulder_link">
    <inertial>
      <origin xyz="0 -0.00193 -0.02561" rpy="1.5707963267948966 0 0"/>
      <mass value="3.761"/>
      <inertia ixx="0.0070021" ixy="0.00000073" ixz="-0.00001053" iyy="0.0064809"
               iyz="0.00049994" izz="0.0065729"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.007 0.004" rpy="0 0 0"/>
      <geometry><box size="0.120 0.135 0.135"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 -0.007 0.004" rpy="0 0 0"/>
      <geometry><box size="0.120 0.135 0.135"/></geometry>
    </collision>
  </link>

  <link name="upper_arm_link">
    <inertial>
      <origin xyz="-0.2125 0 0.11336" rpy="0 0 0"/>
      <mass value="8.058"/>
      <inertia ixx="0.0150589" ixy="-0.000054" ixz="0.00000563" iyy="0.3338809"
               iyz="-0.00000181" izz="0.3324721"/>
    </inertial>
    <visual>
      <origin xyz="-0.212 0 0.135" rpy="0 0 0"/>
      <geometry><box size="0.545 0.120 0.150"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.212 0 0.135" rpy="0 0 0"/>
      <geometry><box size="0.545 0.120 0.150"/></geometry>
    </collision>
  </link>

  <link name="forearm_link">
    <inertial>
      <origin xyz="-0.2422 0 0.0265" rpy="0 0 0"/>
      <mass value="2.846"/>
      <inertia ixx="0.0039963" ixy="-0.00001365" ixz="0.00137272" iyy="0.0787925"
               iyz="-0.0000066" izz="0.0784851"/>
    </inertial>
    <visual>
      <origin xyz="-0.186 0 0.0055" rpy="0 0 0"/>
      <geometry><box size="0.489 0.116 0.110"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.186 0 0.0055" rpy="0 0 0"/>
      <geometry><box size="0.489 0.116 0.110"/></geometry>
    </collision>
  </link>

  <link name="wrist_1_link">
    <inertial>
      <origin xyz="0 -0.01634 -0.0018" rpy="1.5707963267948966 0 0"/>
      <mass value="1.37"/>
      <inertia ixx="0.0016549" ixy="-0.00000282" ixz="-0.00000438" iyy="0.0013596"
               iyz="0.00010157" izz="0.0012628"/>
    </inertial>
    <visual>
      <origin xyz="0 0.0014 -0.0175" rpy="0 0 0"/>
      <geometry><box size="0.079 0.110 0.112"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0.0014 -0.0175" rpy="0 0 0"/>
      <geometry><box size="0.079 0.110 0.112"/></geometry>
    </collision>
  </link>

  <link name="wrist_2_link">
    <inertial>
      <origin xyz="0 0.01634 -0.0018" rpy="-1.5707963267948966 0 0"/>
      <mass value="1.3"/>
      <inertia ixx="0.0013562" ixy="-0.00000274" ixz="0.00000444" iyy="0.0012783"
               iyz="-0.00005048" izz="0.0009661"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.0018 -0.0035" rpy="0 0 0"/>
      <geometry><box size="0.079 0.110 0.085"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 -0.0018 -0.0035" rpy="0 0 0"/>
      <geometry><box size="0.079 0.110 0.085"/></geometry>
    </collision>
  </link>

  <link name="wrist_3_link">
    <inertial>
      <origin xyz="0 0 -0.001159" rpy="0 0 0"/>
      <mass value="0.365"/>
      <inertia ixx="0.00018694" ixy="0.00000006" ixz="-0.00000017" iyy="0.00018908"
               iyz="-0.00000092" izz="0.00025756"/>
    </inertial>
    <!-- ends 1 mm short of the flange face so it never touches the gripper box -->
    <visual>
      <origin xyz="0 -0.0027 -0.0235" rpy="0 0 0"/>
      <geometry><box size="0.075 0.082 0.045"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 -0.0027 -0.0235" rpy="0 0 0"/>
      <geometry><box size="0.075 0.082 0.045"/></geometry>
    </collision>
  </link>

  <link name="base"/>
  <link name="flange"/>
  <link name="tool0"/>

  <!-- ============================== arm joints ============================= -->
  <!-- base_link is REP-103 (x forward); the controller's frames have x backwards. -->
  <joint name="base_link-base_link_inertia" type="fixed">
    <parent link="base_link"/>
    <child link="base_link_inertia"/>
    <origin xyz="0 0 0" rpy="0 0 3.141592653589793"/>
  </joint>

  <!-- The RTDE / controller Base frame; coincides with base_link_inertia. -->
  <joint name="base_link-base_fixed_joint" type="fixed">
    <parent link="base_link"/>
    <child link="base"/>
    <origin xyz="0 0 0" rpy="0 0 3.141592653589793"/>
  </joint>

  <!-- Joint origins: z = d1; alpha1 = pi/2; x = a2; x = a3, z = d4; y = -d5, alpha4 = pi/2;
       y = d6 with the wrist_3 frame turned so its z leaves the flange. -->
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link_inertia"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0.1625" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150.0"
           velocity="3.141592653589793"/>
    <dynamics damping="0" friction="0"/>
  </joint>

  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150.0"
           velocity="3.141592653589793"/>
    <dynamics damping="0" friction="0"/>
  </joint>

  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150.0"
           velocity="3.141592653589793"/>
    <dynamics damping="0" friction="0"/>
  </joint>

  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="-0.3922 0 0.1333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28.0"
           velocity="3.141592653589793"/>
    <dynamics damping="0" friction="0"/>
  </joint>

  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 -0.0997 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28.0"
           velocity="3.141592653589793"/>
    <dynamics damping="0" friction="0"/>
  </joint>

  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0.0996 0" rpy="1.5707963267948966 3.141592653589793 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28.0"
           velocity="3.141592653589793"/>
    <dynamics damping="0" friction="0"/>
  </joint>

  <joint name="wrist_3-flange" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="flange"/>
    <origin xyz="0 0 0" rpy="0 -1.5707963267948966 -1.5707963267948966"/>
  </joint>

  <joint name="flange-tool0" type="fixed">
    <parent link="flange"/>
    <child link="tool0"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 1.5707963267948966"/>
  </joint>

  <!-- ============================ sensor and gripper ========================= -->
  <link name="ft_sensor"/>

  <link name="gripper_base">
    <!-- solid box: its centre is the CoM, 60 mm out; starts 1 mm off the flange face -->
    <inertial>
      <origin xyz="0 0 0.060" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0030353333333333" ixy="0" ixz="0" iyy="0.0016936666666667" iyz="0"
               izz="0.0024083333333333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.060" rpy="0 0 0"/>
      <geometry><box size="0.080 0.150 0.118"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.060" rpy="0 0 0"/>
      <geometry><box size="0.080 0.150 0.118"/></geometry>
    </collision>
  </link>

  <!-- Pad link frames sit at the pad centres (fully open); the box is the pad's contact volume. -->
  <link name="left_pad">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="0.0000062833333333" ixy="0" ixz="0" iyy="0.0000080333333333" iyz="0"
               izz="0.0000022833333333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.022 0.008 0.038"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.022 0.008 0.038"/></geometry>
    </collision>
  </link>

  <link name="right_pad">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="0.0000062833333333" ixy="0" ixz="0" iyy="0.0000080333333333" iyz="0"
               izz="0.0000022833333333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.022 0.008 0.038"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.022 0.008 0.038"/></geometry>
    </collision>
  </link>

  <link name="tcp"/>

  <!-- UR5e: the wrist F/T sensor frame is the tool flange frame. -->
  <joint name="tool0-ft_sensor" type="fixed">
    <parent link="tool0"/>
    <child link="ft_sensor"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <joint name="ft_sensor-gripper_base" type="fixed">
    <parent link="ft_sensor"/>
    <child link="gripper_base"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <!-- Open: pad centre at y = +-(0.070 + 0.004), inner faces at +-0.070. Closing moves each pad
       0.070 m toward the centre; effort = the 2F-140's 125 N grip force, velocity its 0.25 m/s
       finger speed (both upper bounds). -->
  <joint name="left_pad_joint" type="prismatic">
    <parent link="gripper_base"/>
    <child link="left_pad"/>
    <origin xyz="0 0.074 0.200" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.0" upper="0.070" effort="125.0" velocity="0.25"/>
    <dynamics damping="0" friction="0"/>
  </joint>

  <joint name="right_pad_joint" type="prismatic">
    <parent link="gripper_base"/>
    <child link="right_pad"/>
    <origin xyz="0 -0.074 0.200" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="0.070" effort="125.0" velocity="0.25"/>
    <dynamics damping="0" friction="0"/>
    <mimic joint="left_pad_joint" multiplier="1" offset="0"/>
  </joint>

  <joint name="gripper_base-tcp" type="fixed">
    <parent link="gripper_base"/>
    <child link="tcp"/>
    <origin xyz="0 0 0.200" rpy="0 0 0"/>
  </joint>

</robot>
