<?xml version="1.0"?>
<!-- A cabinet with a drawer (prismatic) above a door (revolute). The cabinet frame is the
     bottom centre of its front face with x into the cabinet; the drawer pulls out along -x and
     the door swings outwards. Friction is given per joint in the scenario file. -->
<robot name="cabinet">
  <link name="cabinet">
    <inertial>
      <origin xyz="0.225 0 0.4"/>
      <mass value="20"/>
      <inertia ixx="1.48" iyy="1.40" izz="0.75" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision><origin xyz="0.225 0.24 0.4"/><geometry><box size="0.45 0.02 0.8"/></geometry></collision>
    <collision><origin xyz="0.225 -0.24 0.4"/><geometry><box size="0.45 0.02 0.8"/></geometry></collision>
    <collision><origin xyz="0.225 0 0.79"/><geometry><box size="0.45 0.5 0.02"/></geometry></collision>
    <collision><origin xyz="0.225 0 0.01"/><geometry><box size="0.45 0.5 0.02"/></geometry></collision>
    <collision><origin xyz="0.44 0 0.4"/><geometry><box size="0.02 0.5 0.8"/></geometry></collision>
    <collision><origin xyz="0.225 0 0.56"/><geometry><box size="0.45 0.46 0.02"/></geometry></collision>
  </link>

  <link name="drawer">
    <inertial>
      <origin xyz="0.18 0 -0.03"/>
      <mass value="2.0"/>
      <inertia ixx="0.0413" iyy="0.0354" izz="0.0647" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision><origin xyz="-0.01 0 0"/><geometry><box size="0.02 0.46 0.19"/></geometry></collision>
    <collision><origin xyz="0.2 0 -0.085"/><geometry><box size="0.4 0.42 0.01"/></geometry></collision>
    <collision><origin xyz="0.2 0.205 -0.02"/><geometry><box size="0.4 0.01 0.15"/></geometry></collision>
    <collision><origin xyz="0.2 -0.205 -0.02"/><geometry><box size="0.4 0.01 0.15"/></geometry></collision>
    <collision><origin xyz="0.395 0 -0.02"/><geometry><box size="0.01 0.42 0.15"/></geometry></collision>
    <collision>
      <origin xyz="-0.06 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.01" length="0.14"/></geometry>
    </collision>
  </link>

  <link name="door">
    <inertial>
      <origin xyz="-0.01 -0.24 0"/>
      <mass value="2.5"/>
      <inertia ixx="0.1001" iyy="0.0522" izz="0.0481" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision><origin xyz="-0.01 -0.24 0"/><geometry><box size="0.02 0.48 0.5"/></geometry></collision>
    <collision>
      <origin xyz="-0.05 -0.42 0.1"/>
      <geometry><mesh filename="meshes/bar_handle.obj"/></geometry>
    </collision>
  </link>

  <joint name="drawer_slide" type="prismatic">
    <parent link="cabinet"/>
    <child link="drawer"/>
    <origin xyz="0 0 0.675"/>
    <axis xyz="-1 0 0"/>
    <limit lower="0" upper="0.35" effort="100" velocity="1"/>
  </joint>

  <joint name="door_hinge" type="revolute">
    <parent link="cabinet"/>
    <child link="door"/>
    <origin xyz="0 0.25 0.28"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0" upper="2.0" effort="100" velocity="2"/>
  </joint>
</robot>
