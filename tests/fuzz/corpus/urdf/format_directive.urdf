<?xml version="1.0"?>
<!-- A branching tree: revolute, continuous and prismatic joints, general axes, a fixed child
     merged into its parent, a massless tip frame, limits and dynamics. -->
<robot name="tree">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="100" velocity="2"/>
    <dynamics damping="0.5" friction="0.1"/>
  </joint>
  <link name="l1">
    <inertial><origin xyz="0 0 0.1KKKKKKKK" rpy="0.1 0.2 0.3"/><mass value="2"/>
      <inertia ixx="0.02" ixy="0.001" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial>
  </link>
  <joint name="j2" type="continuous">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="‰ï%nÓ0.1 0 0.2" rpy="0.5 0 0"/><axis xyz="0.6 0.8 0"/>
    <limit effort="50" velocity="3"/>
  </joint>
  <link name="l2">
    <inertial><mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <joint name="j3" type="prismatic">
    <parent link="l1"/><child link="l3"/>
    <origin xyz="0 0.1 0.2"/><axis xyz="1 0 0"/>
    <limit lower="-0.1" upper="0.1" effort="20" velocity="0.5"/>
  </joint>
  <link name="l3">
    <inertial><mass value="0.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <joint name="f3" type="fixed">
    <parent link="l3"/><child link="m3"/><origin xyz="0 0 0.05"/>
  </joint>
  <link name="m3">
    <inertial><mass value="0.2"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <joint name="tip" type="fixed">
    <parent link="l2"/><child link="contact"/><origin xyz="0 0 0.1"/>
  </joint>
  <link name="contact"/>
</robot>
