<?xml version="1.0"?>
<!-- an unexpanded xacro file: two macro invocations that would add two joints (refused: run xacro first) -->
<robot name="xa" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:macro name="seg" params="n parent">
    <link name="l${n}"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1"/></inertial></link>
    <joint name="j${n}" type="revolute"><parent link="${parent}"/><child link="l${n}"/></joint>
  </xacro:macro>
  <link name="base"/>
  <link name="arm"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1"/></inertial></link>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/></joint>
  <xacro:seg n="1" parent="arm"/>
  <xacro:seg n="2" parent="l1"/>
</robot>
