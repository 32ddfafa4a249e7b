<!--
kind: InvalidValue
line: 9
contains: joint "j": <limit> lower 1 is above upper -1
-->
<robot name="r">
  <link name="base"><inertial><mass value="10"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="a"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <joint name="j" type="revolute">
    <parent link="base"/><child link="a"/><axis xyz="0 0 1"/><limit lower="1" upper="-1" effort="1" velocity="1"/>
  </joint>
</robot>
