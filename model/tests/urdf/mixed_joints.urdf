<?xml version="1.0"?>
<!-- A small test robot exercising every supported joint kind, skewed axes, rotated origins,
     fixed chains with masses (lumped) and massless frames, and a prismatic joint. -->
<robot name="mixed_joints">
  <link name="torso">
    <inertial><origin xyz="0.02 -0.01 0.03" rpy="0.1 0.2 0.3"/><mass value="8"/>
      <inertia ixx="0.2" ixy="0.01" ixz="-0.02" iyy="0.3" iyz="0.015" izz="0.25"/></inertial>
    <collision><geometry><box size="0.4 0.2 0.1"/></geometry></collision>
  </link>
  <link name="battery">
    <inertial><origin xyz="0.01 0 0" rpy="0 0 0"/><mass value="2"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.015"/></inertial>
  </link>
  <joint name="battery_mount" type="fixed">
    <origin xyz="-0.1 0.02 -0.05" rpy="0.3 -0.2 0.5"/><parent link="torso"/><child link="battery"/>
  </joint>
  <link name="slider">
    <inertial><origin xyz="0 0 0.05" rpy="0 0 0"/><mass value="1.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.005"/></inertial>
  </link>
  <joint name="lift" type="prismatic">
    <origin xyz="0.1 0 0.05" rpy="0 0.1 0"/><parent link="battery"/><child link="slider"/>
    <axis xyz="0.2 0.1 1"/><limit lower="-0.2" upper="0.3" effort="100" velocity="0.5"/>
  </joint>
  <link name="turret">
    <inertial><origin xyz="0.05 0 0" rpy="0 0 0"/><mass value="1"/>
      <inertia ixx="0.004" ixy="0.0005" ixz="0" iyy="0.006" iyz="0" izz="0.005"/></inertial>
  </link>
  <joint name="spin" type="continuous">
    <origin xyz="0 0 0.1" rpy="0 0 0.4"/><parent link="slider"/><child link="turret"/>
    <axis xyz="0 0 1"/><limit effort="10" velocity="5"/>
  </joint>
  <link name="sensor_mount"/>
  <joint name="sensor_joint" type="fixed">
    <origin xyz="0.2 0 0.02" rpy="1.2 0 -0.3"/><parent link="turret"/><child link="sensor_mount"/>
  </joint>
  <link name="sensor">
    <inertial><mass value="0.3"/><inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0002"/></inertial>
  </link>
  <joint name="sensor_tip" type="fixed">
    <origin xyz="0 0.03 0" rpy="0 0 0"/><parent link="sensor_mount"/><child link="sensor"/>
  </joint>
  <link name="arm">
    <inertial><origin xyz="0.15 0 0" rpy="0 0 0"/><mass value="0.8"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.006" iyz="0" izz="0.006"/></inertial>
  </link>
  <joint name="elbow" type="revolute">
    <origin xyz="0.1 0.05 0" rpy="-0.5 0 0"/><parent link="turret"/><child link="arm"/>
    <axis xyz="0.3 -1 0.2"/><limit lower="-2" upper="2" effort="20" velocity="3"/>
  </joint>
  <link name="leg">
    <inertial><origin xyz="0 0 -0.1" rpy="0 0 0"/><mass value="1.2"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.001"/></inertial>
  </link>
  <joint name="hip" type="revolute">
    <origin xyz="0.15 -0.1 -0.05" rpy="0 0 0"/><parent link="torso"/><child link="leg"/>
    <axis xyz="0 1 0"/><limit lower="-1.5" upper="1.5" effort="40" velocity="6"/>
  </joint>
  <link name="toe"/>
  <joint name="toe_joint" type="fixed">
    <origin xyz="0 0 -0.25"/><parent link="leg"/><child link="toe"/>
  </joint>
</robot>
