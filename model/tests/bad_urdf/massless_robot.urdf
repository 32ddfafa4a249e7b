<!--
kind: InvalidMass
line: 0
contains: total mass is zero
-->
<robot name="r">
  <link name="base"/>
  <link name="a"/>
  <joint name="j" type="fixed"><parent link="base"/><child link="a"/></joint>
</robot>
