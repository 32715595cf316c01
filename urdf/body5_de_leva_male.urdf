<?xml version="1.0"?>
<robot name="body5_de_leva_male">
  <link name="world" />
  <link name="hat">
    <inertial>
      <origin xyz="0.0 0.3305101018447245 0.0" rpy="0 0 0" />
      <mass value="44.004400000000004" />
      <inertia ixx="2.789446144528327" ixy="0" ixz="0" iyy="0.7253645632505384" iyz="0" izz="2.2621373738519224" />
    </inertial>
    <visual>
      <origin xyz="0.0 0.30463199999999996 0.0" rpy="0.0 0.0 0.0" />
      <geometry>
        <box size="0.186164 0.6092639999999999 0.321556" />
      </geometry>
      <material name="c191_191_183_255">
        <color rgba="0.75 0.75 0.72 1.0" />
      </material>
    </visual>
    <visual>
      <origin xyz="0.0 0.7361939999999999 0.0" rpy="0.0 0.0 0.0" />
      <geometry>
        <sphere radius="0.093082" />
      </geometry>
      <material name="c191_191_183_255">
        <color rgba="0.75 0.75 0.72 1.0" />
      </material>
    </visual>
  </link>
  <link name="hat_com" />
  <joint name="hat_com_fixed" type="fixed">
    <parent link="hat" />
    <child link="hat_com" />
    <origin xyz="0.0 0.3305101018447245 0.0" rpy="0 0 0" />
  </joint>
  <link name="sjc" />
  <joint name="sjc_fixed" type="fixed">
    <parent link="hat" />
    <child link="sjc" />
    <origin xyz="0.0 0.6092639999999999 0.0" rpy="0 0 0" />
  </joint>
  <link name="vertex" />
  <joint name="vertex_fixed" type="fixed">
    <parent link="hat" />
    <child link="vertex" />
    <origin xyz="0.0 0.8462 0.0" rpy="0 0 0" />
  </joint>
  <joint name="root" type="planar">
    <parent link="world" />
    <child link="hat" />
    <origin xyz="0.0 0.0 0.0" rpy="0 0 0" />
    <axis xyz="0.0 0.0 1.0" />
  </joint>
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
  <joint name="hip_r" type="revolute">
    <parent link="hat" />
    <child link="thigh_r" />
    <origin xyz="0.0 0.0 0.08313275" rpy="0 0 0" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-0.5235987755982988" upper="2.0943951023931953" effort="1000" velocity="30" />
  </joint>
  <link name="hjc_r" />
  <joint name="hjc_r_fixed" type="fixed">
    <parent link="hat" />
    <child link="hjc_r" />
    <origin xyz="0.0 0.0 0.08313275" rpy="0 0 0" />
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
  <link name="thigh_l">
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
      <material name="c76_114_216_255">
        <color rgba="0.3 0.45 0.85 1.0" />
      </material>
    </visual>
  </link>
  <link name="thigh_l_com" />
  <joint name="thigh_l_com_fixed" type="fixed">
    <parent link="thigh_l" />
    <child link="thigh_l_com" />
    <origin xyz="0.0 -0.1728909 0.0" rpy="0 0 0" />
  </joint>
  <joint name="hip_l" type="revolute">
    <parent link="hat" />
    <child link="thigh_l" />
    <origin xyz="0.0 0.0 -0.08313275" rpy="0 0 0" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-0.5235987755982988" upper="2.0943951023931953" effort="1000" velocity="30" />
  </joint>
  <link name="hjc_l" />
  <joint name="hjc_l_fixed" type="fixed">
    <parent link="hat" />
    <child link="hjc_l" />
    <origin xyz="0.0 0.0 -0.08313275" rpy="0 0 0" />
  </joint>
  <link name="shank_l">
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
      <material name="c76_114_216_255">
        <color rgba="0.3 0.45 0.85 1.0" />
      </material>
    </visual>
  </link>
  <link name="shank_l_com" />
  <joint name="shank_l_com_fixed" type="fixed">
    <parent link="shank_l" />
    <child link="shank_l_com" />
    <origin xyz="0.0 -0.1935206 0.0" rpy="0 0 0" />
  </joint>
  <joint name="knee_l" type="revolute">
    <parent link="thigh_l" />
    <child link="shank_l" />
    <origin xyz="0.0 -0.42219999999999996 0.0" rpy="0 0 0" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-2.443460952792061" upper="0.08726646259971647" effort="1000" velocity="30" />
  </joint>
  <link name="kjc_l" />
  <joint name="kjc_l_fixed" type="fixed">
    <parent link="thigh_l" />
    <child link="kjc_l" />
    <origin xyz="0.0 -0.42219999999999996 0.0" rpy="0 0 0" />
  </joint>
  <link name="ajc_l" />
  <joint name="ajc_l_fixed" type="fixed">
    <parent link="shank_l" />
    <child link="ajc_l" />
    <origin xyz="0.0 -0.43399999999999994 0.0" rpy="0 0 0" />
  </joint>
</robot>
