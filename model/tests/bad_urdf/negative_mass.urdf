<!--
kind: InvalidMass
line: 8
contains: link "arm" <inertial>: mass must not be negative, got -2
-->
<robot name="r">
  <link name="base"><inertial><mass value="10"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="arm"><inertial><mass value="-2"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <joint name="j" type="fixed"><parent link="base"/><child link="arm"/></joint>
</robot>
