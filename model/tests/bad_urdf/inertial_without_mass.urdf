<!--
kind: MalformedXml
line: 7
contains: link "base": missing required <mass> element
-->
<robot name="r">
  <link name="base"><inertial><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
</robot>
