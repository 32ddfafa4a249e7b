<!--
kind: KinematicLoop
line: 8
contains: link "a": is not reachable from the root link
-->
<robot name="r">
  <link name="base"><inertial><mass value="10"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="a"/>
  <link name="b"/>
  <joint name="j1" type="fixed">
    <parent link="a"/><child link="b"/>
  </joint>
  <joint name="j2" type="fixed">
    <parent link="b"/><child link="a"/>
  </joint>
</robot>
