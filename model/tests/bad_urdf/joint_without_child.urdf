<!--
kind: MalformedXml
line: 9
contains: joint "j": missing required <child> element
-->
<robot name="r">
  <link name="base"><inertial><mass value="10"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="a"/>
  <joint name="j" type="fixed">
    <parent link="base"/>
  </joint>
</robot>
