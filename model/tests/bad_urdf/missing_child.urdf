<!--
kind: MissingLink
line: 9
contains: joint "j": child link "ghost" does not exist
-->
<robot name="r">
  <link name="base"><inertial><mass value="10"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="a"/>
  <joint name="j" type="fixed">
    <parent link="base"/><child link="ghost"/>
  </joint>
</robot>
