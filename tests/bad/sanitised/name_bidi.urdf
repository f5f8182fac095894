<?xml version="1.0"?>
<!-- joint and link names with bidirectional-text controls (U+202E, U+2066, U+200F) and a zero-width joiner (accepted; escaped wherever they reach a comment) -->
<robot name="two_link">
  <link name="base"/>
  <link name="arm1">
    <inertial>
      <origin xyz="0.1 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/>
    </inertial>
  </link>
  <link name="arm2">
    <inertial>
      <mass value="1.0"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="tool‮evil‬">
    <inertial>
      <mass value="0.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <joint name="shoulder⁦yaw⁩" type="revolute">
    <parent link="base"/>
    <child link="arm1"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="elbow‏‍joint" type="revolute">
    <origin xyz="0.3 0 0"/>
    <parent link="arm1"/>
    <child link="arm2"/>
    <axis xyz="0 1 0"/>
  </joint>
  <joint name='wrist"); } fn evil() { ("' type="continuous">
    <origin xyz="0.2 0 0"/>
    <parent link="arm2"/>
    <child link="tool‮evil‬"/>
  </joint>
</robot>
