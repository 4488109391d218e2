<?xml version="1.0"?>
<!-- KUKA LBR iiwa 14 R820 with an F/T-sensor shell and a foam contact sphere (ffmpc's own
     description). Kinematics, masses, inertias and limits are those of the model used in the
     force-feedback MPC study (mim_robots, BSD-3-Clause): joints A1..A7 revolute about local z,
     the tool frame `contact` 0.115 m beyond L7 along its z axis. The study locks A7 at 0.
     Collision shapes are coarse primitives; the only one that matters for the polishing task is
     the `contact` sphere (radius 0.015 m). No meshes, no joint damping or friction. -->
<robot name="iiwa14_ft_shell">
  <link name="world"/>
  <joint name="A0" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="world"/>
    <child link="iiwa_base"/>
  </joint>

  <link name="iiwa_base">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="5"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.06" iyz="0" izz="0.03"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.075" rpy="0 0 0"/>
      <geometry><cylinder radius="0.11" length="0.15"/></geometry>
    </collision>
  </link>

  <joint name="A1" type="revolute">
    <origin xyz="0 0 0.1575" rpy="0 0 0"/>
    <parent link="iiwa_base"/>
    <child link="L1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96706" upper="2.96706" effort="320" velocity="1.48353"/>
  </joint>
  <link name="L1">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="3.94781"/>
      <inertia ixx="0.00455" ixy="0" ixz="0" iyy="0.00454" iyz="-0.00001" izz="0.00029"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.2"/></geometry>
    </collision>
  </link>

  <joint name="A2" type="revolute">
    <origin xyz="0 0 0.2025" rpy="2.3561944901923457 -1.5707962635746238 2.3561944901923457"/>
    <parent link="L1"/>
    <child link="L2"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0944" upper="2.0944" effort="320" velocity="1.48353"/>
  </joint>
  <link name="L2">
    <inertial>
      <origin xyz="0.0003 0.059 0.042" rpy="0 0 0"/>
      <mass value="4.50275"/>
      <inertia ixx="0.00032" ixy="0" ixz="0" iyy="0.00010" iyz="0" izz="0.00042"/>
    </inertial>
    <collision>
      <origin xyz="0.1 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.07" length="0.2"/></geometry>
    </collision>
  </link>

  <joint name="A3" type="revolute">
    <origin xyz="0.2045 0 0" rpy="1.5707963267948948 -4.371139000186238E-8 1.5707963705062866"/>
    <parent link="L2"/>
    <child link="L3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96706" upper="2.96706" effort="176" velocity="1.74533"/>
  </joint>
  <link name="L3">
    <inertial>
      <origin xyz="0 0.03 0.13" rpy="0 0 0"/>
      <mass value="2.45520"/>
      <inertia ixx="0.00223" ixy="-0.00005" ixz="0.00007" iyy="0.00219" iyz="0.00007" izz="0.00073"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.2"/></geometry>
    </collision>
  </link>

  <joint name="A4" type="revolute">
    <origin xyz="0 0 0.2155" rpy="1.5707963705062866 0 0"/>
    <parent link="L3"/>
    <child link="L4"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0944" upper="2.0944" effort="176" velocity="1.309"/>
  </joint>
  <link name="L4">
    <inertial>
      <origin xyz="0 0.067 0.034" rpy="0 0 0"/>
      <mass value="2.61155"/>
      <inertia ixx="0.03844" ixy="0.00088" ixz="-0.00112" iyy="0.01144" iyz="-0.00111" izz="0.04958"/>
    </inertial>
    <collision>
      <origin xyz="0 0.09 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.065" length="0.18"/></geometry>
    </collision>
  </link>

  <joint name="A5" type="revolute">
    <origin xyz="0 0.1845 0" rpy="-1.5707963705062866 0 0"/>
    <parent link="L4"/>
    <child link="L5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96706" upper="2.96706" effort="110" velocity="2.26893"/>
  </joint>
  <link name="L5">
    <inertial>
      <origin xyz="0.0001 0.021 0.076" rpy="0 0 0"/>
      <mass value="3.41000"/>
      <inertia ixx="0.00277" ixy="-0.00001" ixz="0.00001" iyy="0.00284" iyz="0" izz="0.00012"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.2"/></geometry>
    </collision>
  </link>

  <joint name="A6" type="revolute">
    <origin xyz="0 -0.0607 0.2155" rpy="2.3561944901923457 -1.5707962635746238 2.3561944901923457"/>
    <parent link="L5"/>
    <child link="L6"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0944" upper="2.0944" effort="40" velocity="2.35619"/>
  </joint>
  <link name="L6">
    <inertial>
      <origin xyz="0 0.0006 0.0004" rpy="0 0 0"/>
      <mass value="3.38795"/>
      <inertia ixx="0.00050" ixy="-0.00005" ixz="-0.00003" iyy="0.00281" iyz="-0.00004" izz="0.00232"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.075"/></geometry>
    </collision>
  </link>

  <joint name="A7" type="revolute">
    <origin xyz="0.081 0 0.0607" rpy="1.5707963267948948 -4.371139000186238E-8 1.5707963705062866"/>
    <parent link="L6"/>
    <child link="L7"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.05433" upper="3.05433" effort="40" velocity="2.35619"/>
  </joint>
  <link name="L7">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <mass value="0.35432"/>
      <inertia ixx="0.00795" ixy="0.00022" ixz="-0.00029" iyy="0.01083" iyz="-0.00029" izz="0.00294"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.04"/></geometry>
    </collision>
  </link>

  <!-- F/T-sensor shell and the foam sphere at its tip. -->
  <joint name="kuka_to_ee_joint" type="fixed">
    <origin xyz="0 0 0.045" rpy="1.57079632679 0 0"/>
    <parent link="L7"/>
    <child link="assembled_ee"/>
  </joint>
  <link name="assembled_ee">
    <inertial>
      <origin xyz="0 0.01892 0" rpy="0 0 0"/>
      <mass value="0.07937"/>
      <inertia ixx="0.000132912903" ixy="0" ixz="0.00000007" iyy="0.000067699" iyz="0.0000000017" izz="0.000128095503"/>
    </inertial>
    <collision>
      <origin xyz="0 0.03 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.04" length="0.06"/></geometry>
    </collision>
  </link>

  <joint name="EE" type="fixed">
    <origin xyz="0 0.07 0" rpy="-1.57079632679 0 0"/>
    <parent link="assembled_ee"/>
    <child link="contact"/>
  </joint>
  <link name="contact">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.014"/>
      <inertia ixx="0.00000126" ixy="0" ixz="0" iyy="0.00000126" iyz="0" izz="0.00000126"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.015"/></geometry>
    </collision>
  </link>
</robot>
