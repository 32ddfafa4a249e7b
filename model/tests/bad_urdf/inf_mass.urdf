<!--
kind: NonFinite
line: 7
contains: link "base" <inertial>: <mass value> contains inf
-->
<robot name="r">
  <link name="base"><inertial><mass value="inf"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
</robot>
