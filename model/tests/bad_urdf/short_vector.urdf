<!--
kind: InvalidValue
line: 11
contains: joint "j": <origin xyz="0 1">: expected 3 numbers
-->
<robot name="r">
  <link name="base"><inertial><mass value="10"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="a"/>
  <joint name="j" type="fixed">
    <parent link="base"/><child link="a"/>
    <origin xyz="0 1"/>
  </joint>
</robot>
