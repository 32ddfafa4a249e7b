<!--
kind: MalformedXml
line: 8
contains: <link>: missing the name attribute
-->
<robot name="r">
  <link name="base"><inertial><mass value="10"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link/>
</robot>
