<?xml version="1.0"?>
<robot name="leg3_de_leva_male">
  <link name="world" />
  <link name="thigh_r">
    <inertial>
      <origin xyz="0.0 -0.1728909 0.0" rpy="0 0 0" />
      <mass value="10.3368" />
      <inertia ixx="0.19944096521681529" ixy="0" ixz="0" iyy="0.040906762398522895" iyz="0" izz="0.19944096521681529" />
    </inertial>
    <visual>
      <origin xyz="0.0 -0.21109999999999998 0.0" rpy="1.5707963267948966 0.0 0.0" />
      <geometry>
        <cylinder radius="0.054886" length="0.42219999999999996" />
      </geometry>
      <material name="c216_89_76_255">
        <color rgba="0.85 0.35 0.3 1.0" />
      </material>
    </visual>
  </link>
  <link name="thigh_r_com" />
  <joint name="thigh_r_com_fixed" type="fixed">
    <parent link="thigh_r" />
    <child link="thigh_r_com" />
    <origin xyz="0.0 -0.1728909 0.0" rpy="0 0 0" />
  </joint>
  <link name="hjc_r" />
  <joint name="hjc_r_fixed" type="fixed">
    <parent link="thigh_r" />
    <child link="hjc_r" />
    <origin xyz="0.0 0.0 0.0" rpy="0 0 0" />
  </joint>
  <link name="shank_r">
    <inertial>
      <origin xyz="0.0 -0.1935206 0.0" rpy="0 0 0" />
      <mass value="3.1609" />
      <inertia ixx="0.03871422558800999" ixy="0" ixz="0" iyy="0.0063163278625636" iyz="0" izz="0.036913813159280384" />
    </inertial>
    <visual>
      <origin xyz="0.0 -0.21699999999999997 0.0" rpy="1.5707963267948966 0.0 0.0" />
      <geometry>
        <cylinder radius="0.03905999999999999" length="0.43399999999999994" />
      </geometry>
      <material name="c216_89_76_255">
        <color rgba="0.85 0.35 0.3 1.0" />
      </material>
    </visual>
  </link>
  <link name="shank_r_com" />
  <joint name="shank_r_com_fixed" type="fixed">
    <parent link="shank_r" />
    <child link="shank_r_com" />
    <origin xyz="0.0 -0.1935206 0.0" rpy="0 0 0" />
  </joint>
  <joint name="knee_r" type="revolute">
    <parent link="thigh_r" />
    <child link="shank_r" />
    <origin xyz="0.0 -0.42219999999999996 0.0" rpy="0 0 0" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-2.443460952792061" upper="0.08726646259971647" effort="1000" velocity="30" />
  </joint>
  <link name="kjc_r" />
  <joint name="kjc_r_fixed" type="fixed">
    <parent link="thigh_r" />
    <child link="kjc_r" />
    <origin xyz="0.0 -0.42219999999999996 0.0" rpy="0 0 0" />
  </joint>
  <link name="ajc_r" />
  <joint name="ajc_r_fixed" type="fixed">
    <parent link="shank_r" />
    <child link="ajc_r" />
    <origin xyz="0.0 -0.43399999999999994 0.0" rpy="0 0 0" />
  </joint>
  <link name="foot_r">
    <inertial>
      <origin xyz="0.05200715 -0.067899 0.0" rpy="0 0 0" />
      <mass value="1.0001" />
      <inertia ixx="0.001024384047521936" ixy="0" ixz="0" iyy="0.00440033441433249" iyz="0" izz="0.003999001850449025" />
    </inertial>
    <visual>
      <origin xyz="0.067106 -0.0339495 0.0" rpy="0.0 0.0 0.0" />
      <geometry>
        <box size="0.2581 0.067899 0.090335" />
      </geometry>
      <material name="c216_89_76_255">
        <color rgba="0.85 0.35 0.3 1.0" />
      </material>
    </visual>
  </link>
  <link name="foot_r_com" />
  <joint name="foot_r_com_fixed" type="fixed">
    <parent link="foot_r" />
    <child link="foot_r_com" />
    <origin xyz="0.05200715 -0.067899 0.0" rpy="0 0 0" />
  </joint>
  <link name="heel_r" />
  <joint name="heel_r_fixed" type="fixed">
    <parent link="foot_r" />
    <child link="heel_r" />
    <origin xyz="-0.061944 -0.067899 0.0" rpy="0 0 0" />
  </joint>
  <link name="toe_r" />
  <joint name="toe_r_fixed" type="fixed">
    <parent link="foot_r" />
    <child link="toe_r" />
    <origin xyz="0.196156 -0.067899 0.0" rpy="0 0 0" />
  </joint>
  <link name="mth_r" />
  <joint name="mth_r_fixed" type="fixed">
    <parent link="foot_r" />
    <child link="mth_r" />
    <origin xyz="0.118726 -0.067899 0.0" rpy="0 0 0" />
  </joint>
  <link name="sole_r" />
  <joint name="sole_r_fixed" type="fixed">
    <parent link="foot_r" />
    <child link="sole_r" />
    <origin xyz="0.0 -0.067899 0.0" rpy="0 0 0" />
  </joint>
  <joint name="ankle_r" type="revolute">
    <parent link="shank_r" />
    <child link="foot_r" />
    <origin xyz="0.0 -0.43399999999999994 0.0" rpy="0 0 0" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-0.8726646259971648" upper="0.3490658503988659" effort="1000" velocity="30" />
  </joint>
  <joint name="root" type="planar">
    <parent link="world" />
    <child link="thigh_r" />
    <origin xyz="0.0 0.0 0.0" rpy="0 0 0" />
    <axis xyz="0.0 0.0 1.0" />
  </joint>
</robot>
