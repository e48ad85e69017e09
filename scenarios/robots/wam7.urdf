<?xml version="1.0"?>
<!--
  7-DoF Barrett WAM arm (4-DoF WAM with the 3-DoF wrist), without hand, written for ipsim from the
  published kinematics and mass properties.

  Kinematics: libbarrett wam7w.conf, classic (standard) Denavit-Hartenberg, per joint i:
      i   a_i [m]   alpha_i      d_i [m]   theta offset
      1    0        -pi/2        0         0
      2    0         pi/2        0         0
      3    0.045    -pi/2        0.55      0
      4   -0.045     pi/2        0         0
      5    0        -pi/2        0.3       0
      6    0         pi/2        0         0
      7    0         0           0.06      0
  with T_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i). Row 7 puts frame 7 on the tool flange, z out
  of the flange, as the common WAM DH tables do. libbarrett itself writes row 7 as alpha = -pi/2,
  d = 0.0609 followed by a "toolplate" rotation of +pi/2 about x; the rotations cancel, and this
  file uses the rounded d_7 = 0.060 m, so its flange lies 0.9 mm closer to the wrist.

  How a joint encodes a DH row: Rz(q) commutes with Tz(d), and Rz(q) Rx(alpha) =
  Rx(alpha) R(axis, q) with axis = Rx(-alpha) z = (0, sin alpha, cos alpha). So joint j_i has
      origin xyz = (a_{i-1}, 0, d_i), rpy = (alpha_i, 0, 0), axis = (0, sin alpha_i, cos alpha_i)
  (a_0 = 0), and the frame of wam_link<i> is L_i = F_i Tx(-a_i), where F_i is DH frame i. For
  links 1, 2, 5, 6 and 7 (a_i = 0) the link frame IS the DH frame; wam_link7 is the tool flange.
  For wam_link3 and wam_link4 (a_i = +-0.045 m) no URDF revolute joint can place the child frame
  at the DH origin, because that origin is off the joint's own axis; their frames keep the DH
  orientation and sit a_i back along x_i, on the joint axis. Their centres of mass below are the
  published ones shifted by +a_i along x accordingly. Forward kinematics of this file equals the
  DH table exactly for the flange and for every frame F_i = L_i Tx(a_i).

  Joint limits (rad), the WAM's commonly used joint ranges: +-2.6, +-2.0, +-2.8, -0.9..3.1,
  -4.76..1.24, +-1.6, +-3.0. urdfdom requires effort and velocity attributes on revolute limits,
  but ipsim reads neither (its own controller bounds torques); the numbers given are placeholders
  of the right order (tens of N m at the shoulder, a few at the wrist), not published ratings.

  Mass properties: github.com/BarrettTechnology/libbarrett, config/wam7w.conf (the same in
  trunk/config/wam7.conf), section "dynamics", commented "From inertial specifications Sept 2008";
  links 4 to 7 there carry CAD mass properties (8 significant digits) of the elbow and wrist.
  Mass in kg; centre of mass in the link (DH) frame, m; inertia tensor about the centre of mass
  in axes parallel to the link frame, kg m^2 (about the link origin the tensors would violate the
  parallel-axis bound, so they are about the com). Values are copied unrounded; only the com of
  links 3 and 4 is shifted as explained above. They differ from an older, rounded table for links
  4 and 5 (2.40 kg and 0.12 kg there; 2.173 kg and 0.357 kg here). The link-7 tensor has its
  largest moment about z (the flange axis) and its com 3.4 mm behind the flange, which fits the
  flange frame (alpha_7 = 0) rather than libbarrett's rotated row-7 frame.

  Damping: none. libbarrett's configuration carries no joint viscous-friction values and no
  other published source was found, so no <dynamics> element is given.

  Collision geometry: rough cylinders and a box in each link frame, sized after the WAM's outer
  dimensions (upper arm ~0.1 m and forearm ~0.08 m diameter, wrist ~0.08 m); they are for contact
  and rendering, not for mass (the mass properties above are given explicitly). Adjacent links'
  shapes overlap at the joints, as real housings do: contact between links of the arm itself
  should be filtered out by whoever assembles the arm.
-->
<robot name="wam7">

  <!-- Base frame: origin at the shoulder (intersection of joints 1 and 2), z up along joint 1.
       The base housing under the shoulder is fixed to the world. -->
  <link name="wam_base">
    <collision>
      <origin xyz="0 0 -0.25" rpy="0 0 0"/>
      <geometry><box size="0.26 0.26 0.2"/></geometry>
    </collision>
  </link>

  <joint name="j1" type="revolute">
    <parent link="wam_base"/>
    <child link="wam_link1"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.6" upper="2.6" effort="40" velocity="2"/>
  </joint>

  <!-- Shoulder yaw column: y1 points down along joint 1, z1 is the joint 2 axis. -->
  <link name="wam_link1">
    <inertial>
      <origin xyz="-0.00443 0.12189 -0.00066" rpy="0 0 0"/>
      <mass value="10.7677"/>
      <inertia ixx="0.13488033" ixy="-0.00213041" ixz="-0.00012485"
               iyy="0.11328369" iyz="0.00068555" izz="0.0904633"/>
    </inertial>
    <collision>
      <origin xyz="0 0.08 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.1" length="0.16"/></geometry>
    </collision>
  </link>

  <joint name="j2" type="revolute">
    <parent link="wam_link1"/>
    <child link="wam_link2"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" effort="40" velocity="2"/>
  </joint>

  <!-- Shoulder pitch housing: y2 is the joint 2 axis, z2 points along the upper arm. -->
  <link name="wam_link2">
    <inertial>
      <origin xyz="-0.00237 0.03106 0.01542" rpy="0 0 0"/>
      <mass value="3.8749"/>
      <inertia ixx="0.02140958" ixy="0.00027172" ixz="0.00002461"
               iyy="0.01377875" iyz="-0.0018192" izz="0.01558906"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.08" length="0.16"/></geometry>
    </collision>
  </link>

  <joint name="j3" type="revolute">
    <parent link="wam_link2"/>
    <child link="wam_link3"/>
    <origin xyz="0 0 0.55" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.8" upper="2.8" effort="20" velocity="2"/>
  </joint>

  <!-- Upper arm: frame on the joint 3 axis at the elbow height, y3 points back to the shoulder;
       the DH frame 3 (elbow, z3 = joint 4 axis) is 0.045 m along x3 from here. -->
  <link name="wam_link3">
    <inertial>
      <origin xyz="0.00674 0.20751 0.00003" rpy="0 0 0"/>
      <mass value="1.8023"/>
      <inertia ixx="0.05911077" ixy="-0.00249612" ixz="0.00000738"
               iyy="0.0032455" iyz="-0.00001767" izz="0.05927043"/>
    </inertial>
    <collision>
      <origin xyz="0 0.3 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.05" length="0.45"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.045 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.1"/></geometry>
    </collision>
  </link>

  <joint name="j4" type="revolute">
    <parent link="wam_link3"/>
    <child link="wam_link4"/>
    <origin xyz="0.045 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.9" upper="3.1" effort="20" velocity="2"/>
  </joint>

  <!-- Forearm: frame on the joint 4 axis (the DH frame 3 origin), z4 along the forearm; the DH
       frame 4 is 0.045 m along -x4 from here, on the forearm's axis. -->
  <link name="wam_link4">
    <inertial>
      <origin xyz="-0.03946592 0.00006822 0.11927695" rpy="0 0 0"/>
      <mass value="2.17266212"/>
      <inertia ixx="0.01067491" ixy="0.00004503" ixz="-0.00135557"
               iyy="0.01058659" iyz="-0.00011002" izz="0.00282036"/>
    </inertial>
    <collision>
      <origin xyz="-0.045 0 0.165" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.23"/></geometry>
    </collision>
  </link>

  <joint name="j5" type="revolute">
    <parent link="wam_link4"/>
    <child link="wam_link5"/>
    <origin xyz="-0.045 0 0.3" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-4.76" upper="1.24" effort="5" velocity="3"/>
  </joint>

  <!-- Wrist yaw: origin at the wrist centre, z5 is the joint 6 axis. -->
  <link name="wam_link5">
    <inertial>
      <origin xyz="0.00005483 0.02886286 0.00148493" rpy="0 0 0"/>
      <mass value="0.35655692"/>
      <inertia ixx="0.00037112" ixy="-0.00000008" ixz="-0.00000003"
               iyy="0.00019434" iyz="-0.00001613" izz="0.00038209"/>
    </inertial>
    <collision>
      <origin xyz="0 0.02 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.08"/></geometry>
    </collision>
  </link>

  <joint name="j6" type="revolute">
    <parent link="wam_link5"/>
    <child link="wam_link6"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="1.6" effort="5" velocity="3"/>
  </joint>

  <!-- Wrist pitch: origin at the wrist centre, z6 is the joint 7 axis towards the flange. -->
  <link name="wam_link6">
    <inertial>
      <origin xyz="-0.00005923 -0.01686123 0.02419052" rpy="0 0 0"/>
      <mass value="0.40915886"/>
      <inertia ixx="0.00054889" ixy="0.00000019" ixz="-0.0000001"
               iyy="0.00023846" iyz="-0.0000443" izz="0.00045133"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.05"/></geometry>
    </collision>
  </link>

  <joint name="j7" type="revolute">
    <parent link="wam_link6"/>
    <child link="wam_link7"/>
    <origin xyz="0 0 0.06" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0" upper="3.0" effort="2" velocity="3"/>
  </joint>

  <!-- Wrist twist: the tool flange, origin on the flange face, z out of the flange. -->
  <link name="wam_link7">
    <inertial>
      <origin xyz="0.00014836 0.00007252 -0.00335185" rpy="0 0 0"/>
      <mass value="0.0754827"/>
      <inertia ixx="0.00003911" ixy="0.00000019" ixz="0"
               iyy="0.00003877" iyz="0" izz="0.00007614"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.005" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.01"/></geometry>
    </collision>
  </link>

</robot>
