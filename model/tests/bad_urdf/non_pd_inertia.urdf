<!--
kind: InvalidInertia
line: 8
contains: link "arm" <inertial>: inertia is not positive definite
-->
<robot name="r">
  <link name="base"><inertial><mass value="10"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="arm"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0.5" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <joint name="j" type="fixed"><parent link="base"/><child link="arm"/></joint>
</robot>
