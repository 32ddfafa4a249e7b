<!--
kind: KinematicLoop
line: 16
contains: link "c" already has parent joint "j1"
-->
<robot name="r">
  <link name="base"><inertial><mass value="10"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="a"/>
  <link name="c"/>
  <joint name="j0" type="fixed">
    <parent link="base"/><child link="a"/>
  </joint>
  <joint name="j1" type="fixed">
    <parent link="base"/><child link="c"/>
  </joint>
  <joint name="j2" type="fixed">
    <parent link="a"/><child link="c"/>
  </joint>
</robot>
