<?xml version="1.0"?>
<robot name="leg3_de_leva_female">
  <link name="world" />
  <link name="thigh_r">
    <inertial>
      <origin xyz="0.0 -0.13310219999999998 0.0" rpy="0 0 0" />
      <mass value="9.149734973497349" />
      <inertia ixx="0.16917501801679752" ixy="0" ixz="0" iyy="0.032607201568972274" iyz="0" izz="0.16462139075912782" />
    </inertial>
    <visual>
      <origin xyz="0.0 -0.18425 0.0" rpy="1.5707963267948966 0.0 0.0" />
      <geometry>
        <cylinder radius="0.047905" length="0.3685" />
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
    <origin xyz="0.0 -0.13310219999999998 0.0" rpy="0 0 0" />
  </joint>
  <link name="hjc_r" />
  <joint name="hjc_r_fixed" type="fixed">
    <parent link="thigh_r" />
    <child link="hjc_r" />
    <origin xyz="0.0 0.0 0.0" rpy="0 0 0" />
  </joint>
  <link name="shank_r">
    <inertial>
      <origin xyz="0.0 -0.19090368 0.0" rpy="0 0 0" />
      <mass value="2.9776877687768772" />
      <inertia ixx="0.04086845405627851" ixy="0" ixz="0" iyy="0.004812996270921595" iyz="0" izz="0.03967090890943804" />
    </inertial>
    <visual>
      <origin xyz="0.0 -0.21615 0.0" rpy="1.5707963267948966 0.0 0.0" />
      <geometry>
        <cylinder radius="0.038907" length="0.4323" />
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
    <origin xyz="0.0 -0.19090368 0.0" rpy="0 0 0" />
  </joint>
  <joint name="knee_r" type="revolute">
    <parent link="thigh_r" />
    <child link="shank_r" />
    <origin xyz="0.0 -0.3685 0.0" rpy="0 0 0" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-2.443460952792061" upper="0.08726646259971647" effort="1000" velocity="30" />
  </joint>
  <link name="kjc_r" />
  <joint name="kjc_r_fixed" type="fixed">
    <parent link="thigh_r" />
    <child link="kjc_r" />
    <origin xyz="0.0 -0.3685 0.0" rpy="0 0 0" />
  </joint>
  <link name="ajc_r" />
  <joint name="ajc_r_fixed" type="fixed">
    <parent link="shank_r" />
    <child link="ajc_r" />
    <origin xyz="0.0 -0.4323 0.0" rpy="0 0 0" />
  </joint>
  <link name="foot_r">
    <inertial>
      <origin xyz="0.03684761999999999 -0.067665 0.0" rpy="0 0 0" />
      <mass value="0.7985898589858985" />
      <inertia ixx="0.0008042021214677688" ixy="0" ixz="0" iyy="0.00372115697227576" iyz="0" izz="0.0032399926161778667" />
    </inertial>
    <visual>
      <origin xyz="0.059358 -0.0338325 0.0" rpy="0.0 0.0 0.0" />
      <geometry>
        <box size="0.2283 0.067665 0.07990499999999999" />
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
    <origin xyz="0.03684761999999999 -0.067665 0.0" rpy="0 0 0" />
  </joint>
  <link name="heel_r" />
  <joint name="heel_r_fixed" type="fixed">
    <parent link="foot_r" />
    <child link="heel_r" />
    <origin xyz="-0.054792 -0.067665 0.0" rpy="0 0 0" />
  </joint>
  <link name="toe_r" />
  <joint name="toe_r_fixed" type="fixed">
    <parent link="foot_r" />
    <child link="toe_r" />
    <origin xyz="0.173508 -0.067665 0.0" rpy="0 0 0" />
  </joint>
  <link name="mth_r" />
  <joint name="mth_r_fixed" type="fixed">
    <parent link="foot_r" />
    <child link="mth_r" />
    <origin xyz="0.10501799999999997 -0.067665 0.0" rpy="0 0 0" />
  </joint>
  <link name="sole_r" />
  <joint name="sole_r_fixed" type="fixed">
    <parent link="foot_r" />
    <child link="sole_r" />
    <origin xyz="0.0 -0.067665 0.0" rpy="0 0 0" />
  </joint>
  <joint name="ankle_r" type="revolute">
    <parent link="shank_r" />
    <child link="foot_r" />
    <origin xyz="0.0 -0.4323 0.0" rpy="0 0 0" />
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
