<!--
kind: UnknownJointType
line: 9
contains: joint type "ball" is unknown
-->
<robot name="r">
  <link name="base"><inertial><mass value="10"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="a"/>
  <joint name="knee" type="ball">
    <parent link="base"/><child link="a"/>
  </joint>
</robot>
