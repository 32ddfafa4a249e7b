<!--
kind: MalformedXml
line: 6
contains: root must be a single <robot>
-->
<model name="r">
</model>
