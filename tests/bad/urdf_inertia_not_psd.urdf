<?xml version="1.0"?>
<!-- paper 003's platform inertia -->
<robot name="two_link">
  <link name="base"/>
  <link name="arm1">
    <inertial>
      <origin xyz="0.1 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.034" ixy="-3.14e-8" ixz="-4.208e-2" iyy="0.067" iyz="3.142e-3" izz="0.033"/>
    </inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="arm1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="50" velocity="3"/>
  </joint>
</robot>
