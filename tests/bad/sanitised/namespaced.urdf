<?xml version="1.0"?>
<!-- elements and attributes in foreign namespaces: <g:link>, <g:joint> and q:name are not URDF and are ignored with a warning (accepted, 1 DOF) -->
<robot name="ns" xmlns:q="http://example.org/q" xmlns:g="http://example.org/g">
  <link name="base"/>
  <link q:name="evil" name="arm"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1"/></inertial></link>
  <g:link name="ghost"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1"/></inertial></g:link>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/></joint>
  <g:joint name="j2" type="revolute"><parent link="arm"/><child link="ghost"/></g:joint>
</robot>
