<?xml version="1.0"?>
<robot name="kneed_hsu_chen">
  <link name="world" />
  <link name="stance_leg">
    <inertial>
      <origin xyz="0.0 0.375 0.0" rpy="0 0 0" />
      <mass value="0.05" />
      <inertia ixx="0.0" ixy="0" ixz="0" iyy="0.0" iyz="0" izz="0.0" />
    </inertial>
    <visual>
      <origin xyz="0.0 0.5 0.0" rpy="1.5707963267948966 0.0 0.0" />
      <geometry>
        <cylinder radius="0.02" length="1.0" />
      </geometry>
      <material name="c216_89_76_255">
        <color rgba="0.85 0.35 0.3 1.0" />
      </material>
    </visual>
  </link>
  <joint name="stance_pivot" type="revolute">
    <parent link="world" />
    <child link="stance_leg" />
    <origin xyz="0.0 0.0 0.0" rpy="0 0 0" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="1000" velocity="30" />
  </joint>
  <link name="stance_thigh_mass">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0 0 0" />
      <mass value="0.5" />
      <inertia ixx="0.0" ixy="0" ixz="0" iyy="0.0" iyz="0" izz="0.0" />
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0" />
      <geometry>
        <sphere radius="0.04" />
      </geometry>
      <material name="c216_89_76_255">
        <color rgba="0.85 0.35 0.3 1.0" />
      </material>
    </visual>
  </link>
  <joint name="stance_thigh_mass_fixed" type="fixed">
    <parent link="stance_leg" />
    <child link="stance_thigh_mass" />
    <origin xyz="0.0 0.675 0.0" rpy="0 0 0" />
  </joint>
  <link name="hip_mass">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0 0 0" />
      <mass value="0.5" />
      <inertia ixx="0.0" ixy="0" ixz="0" iyy="0.0" iyz="0" izz="0.0" />
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0" />
      <geometry>
        <sphere radius="0.05" />
      </geometry>
      <material name="c76_76_76_255">
        <color rgba="0.3 0.3 0.3 1.0" />
      </material>
    </visual>
  </link>
  <joint name="hip_mass_fixed" type="fixed">
    <parent link="stance_leg" />
    <child link="hip_mass" />
    <origin xyz="0.0 1.0 0.0" rpy="0 0 0" />
  </joint>
  <link name="hip_point" />
  <joint name="hip_point_fixed" type="fixed">
    <parent link="stance_leg" />
    <child link="hip_point" />
    <origin xyz="0.0 1.0 0.0" rpy="0 0 0" />
  </joint>
  <link name="stance_knee" />
  <joint name="stance_knee_fixed" type="fixed">
    <parent link="stance_leg" />
    <child link="stance_knee" />
    <origin xyz="0.0 0.5 0.0" rpy="0 0 0" />
  </joint>
  <link name="swing_thigh">
    <inertial>
      <origin xyz="0.0 -0.325 0.0" rpy="0 0 0" />
      <mass value="0.5" />
      <inertia ixx="0.0" ixy="0" ixz="0" iyy="0.0" iyz="0" izz="0.0" />
    </inertial>
    <visual>
      <origin xyz="0.0 -0.25 0.0" rpy="1.5707963267948966 0.0 0.0" />
      <geometry>
        <cylinder radius="0.02" length="0.5" />
      </geometry>
      <material name="c76_114_216_255">
        <color rgba="0.3 0.45 0.85 1.0" />
      </material>
    </visual>
  </link>
  <joint name="hip" type="revolute">
    <parent link="stance_leg" />
    <child link="swing_thigh" />
    <origin xyz="0.0 1.0 0.0" rpy="0 0 0" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="1000" velocity="30" />
  </joint>
  <link name="knee_point" />
  <joint name="knee_point_fixed" type="fixed">
    <parent link="swing_thigh" />
    <child link="knee_point" />
    <origin xyz="0.0 -0.5 0.0" rpy="0 0 0" />
  </joint>
  <link name="swing_shank">
    <inertial>
      <origin xyz="0.0 -0.125 0.0" rpy="0 0 0" />
      <mass value="0.05" />
      <inertia ixx="0.0" ixy="0" ixz="0" iyy="0.0" iyz="0" izz="0.0" />
    </inertial>
    <visual>
      <origin xyz="0.0 -0.25 0.0" rpy="1.5707963267948966 0.0 0.0" />
      <geometry>
        <cylinder radius="0.02" length="0.5" />
      </geometry>
      <material name="c76_114_216_255">
        <color rgba="0.3 0.45 0.85 1.0" />
      </material>
    </visual>
  </link>
  <joint name="knee" type="revolute">
    <parent link="swing_thigh" />
    <child link="swing_shank" />
    <origin xyz="0.0 -0.5 0.0" rpy="0 0 0" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-1.5707963267948966" upper="0.0" effort="1000" velocity="30" />
  </joint>
  <link name="swing_foot" />
  <joint name="swing_foot_fixed" type="fixed">
    <parent link="swing_shank" />
    <child link="swing_foot" />
    <origin xyz="0.0 -0.5 0.0" rpy="0 0 0" />
  </joint>
</robot>
