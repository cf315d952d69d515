<?xml version="1.0"?>
<!-- Generated from the MJCF model astrocpg/robot/hexapod.xml by astrocpg.robot.urdf
     (the command: astrocpg ros urdf, option out). Do not edit: regenerate. -->
<robot name="astrocpg_hexapod">
  <material name="body">
    <color rgba="0.15 0.35 0.65 1" />
  </material>
  <material name="servo">
    <color rgba="0.1 0.1 0.1 1" />
  </material>
  <material name="leg">
    <color rgba="0.85 0.55 0.15 1" />
  </material>
  <material name="foot">
    <color rgba="0.2 0.2 0.2 1" />
  </material>
  <link name="base_link" />
  <link name="torso">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <mass value="0.6" />
      <inertia ixx="0.0008" ixy="0" ixz="0" iyy="0.0025" iyz="0" izz="0.00314" />
    </inertial>
    <visual name="torso_visual">
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <box size="0.22 0.12 0.04" />
      </geometry>
      <material name="body" />
    </visual>
    <collision name="torso_collision">
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <box size="0.22 0.12 0.04" />
      </geometry>
    </collision>
  </link>
  <link name="LF_coxa_link">
    <inertial>
      <origin xyz="0.0175 0 0" rpy="0 0 0" />
      <mass value="0.07" />
      <inertia ixx="6.18333333e-06" ixy="0" ixz="0" iyy="1.05058333e-05" iyz="0" izz="9.96916667e-06" />
    </inertial>
    <visual name="LF_coxa_link_visual">
      <origin xyz="0.0175 0 0" rpy="0 0 0" />
      <geometry>
        <box size="0.035 0.022 0.024" />
      </geometry>
      <material name="servo" />
    </visual>
    <collision name="LF_coxa_link_collision">
      <origin xyz="0.0175 0 0" rpy="0 0 0" />
      <geometry>
        <box size="0.035 0.022 0.024" />
      </geometry>
    </collision>
  </link>
  <link name="LF_tibia_link">
    <inertial>
      <origin xyz="0.036 0 -0.045" rpy="0 0 0" />
      <mass value="0.03" />
      <inertia ixx="2.06225271e-05" ixy="0" ixz="1.58812562e-05" iyy="3.3327532e-05" iyz="0" izz="1.34759618e-05" />
    </inertial>
    <visual name="LF_tibia_link_visual">
      <origin xyz="0.03 0 -0.0375" rpy="0 -0.674740942 0" />
      <geometry>
        <cylinder radius="0.006" length="0.0960468636" />
      </geometry>
      <material name="leg" />
    </visual>
    <collision name="LF_tibia_link_collision">
      <origin xyz="0.03 0 -0.0375" rpy="0 -0.674740942 0" />
      <geometry>
        <cylinder radius="0.006" length="0.0960468636" />
      </geometry>
    </collision>
    <visual name="LF_foot_visual">
      <origin xyz="0.06 0 -0.075" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.012" />
      </geometry>
      <material name="foot" />
    </visual>
    <collision name="LF_foot_collision">
      <origin xyz="0.06 0 -0.075" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.012" />
      </geometry>
    </collision>
  </link>
  <link name="LM_coxa_link">
    <inertial>
      <origin xyz="0.0175 0 0" rpy="0 0 0" />
      <mass value="0.07" />
      <inertia ixx="6.18333333e-06" ixy="0" ixz="0" iyy="1.05058333e-05" iyz="0" izz="9.96916667e-06" />
    </inertial>
    <visual name="LM_coxa_link_visual">
      <origin xyz="0.0175 0 0" rpy="0 0 0" />
      <geometry>
        <box size="0.035 0.022 0.024" />
      </geometry>
      <material name="servo" />
    </visual>
    <collision name="LM_coxa_link_collision">
      <origin xyz="0.0175 0 0" rpy="0 0 0" />
      <geometry>
        <box size="0.035 0.022 0.024" />
      </geometry>
    </collision>
  </link>
  <link name="LM_tibia_link">
    <inertial>
      <origin xyz="0.036 0 -0.045" rpy="0 0 0" />
      <mass value="0.03" />
      <inertia ixx="2.06225271e-05" ixy="0" ixz="1.58812562e-05" iyy="3.3327532e-05" iyz="0" izz="1.34759618e-05" />
    </inertial>
    <visual name="LM_tibia_link_visual">
      <origin xyz="0.03 0 -0.0375" rpy="0 -0.674740942 0" />
      <geometry>
        <cylinder radius="0.006" length="0.0960468636" />
      </geometry>
      <material name="leg" />
    </visual>
    <collision name="LM_tibia_link_collision">
      <origin xyz="0.03 0 -0.0375" rpy="0 -0.674740942 0" />
      <geometry>
        <cylinder radius="0.006" length="0.0960468636" />
      </geometry>
    </collision>
    <visual name="LM_foot_visual">
      <origin xyz="0.06 0 -0.075" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.012" />
      </geometry>
      <material name="foot" />
    </visual>
    <collision name="LM_foot_collision">
      <origin xyz="0.06 0 -0.075" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.012" />
      </geometry>
    </collision>
  </link>
  <link name="LH_coxa_link">
    <inertial>
      <origin xyz="0.0175 0 0" rpy="0 0 0" />
      <mass value="0.07" />
      <inertia ixx="6.18333333e-06" ixy="0" ixz="0" iyy="1.05058333e-05" iyz="0" izz="9.96916667e-06" />
    </inertial>
    <visual name="LH_coxa_link_visual">
      <origin xyz="0.0175 0 0" rpy="0 0 0" />
      <geometry>
        <box size="0.035 0.022 0.024" />
      </geometry>
      <material name="servo" />
    </visual>
    <collision name="LH_coxa_link_collision">
      <origin xyz="0.0175 0 0" rpy="0 0 0" />
      <geometry>
        <box size="0.035 0.022 0.024" />
      </geometry>
    </collision>
  </link>
  <link name="LH_tibia_link">
    <inertial>
      <origin xyz="0.036 0 -0.045" rpy="0 0 0" />
      <mass value="0.03" />
      <inertia ixx="2.06225271e-05" ixy="0" ixz="1.58812562e-05" iyy="3.3327532e-05" iyz="0" izz="1.34759618e-05" />
    </inertial>
    <visual name="LH_tibia_link_visual">
      <origin xyz="0.03 0 -0.0375" rpy="0 -0.674740942 0" />
      <geometry>
        <cylinder radius="0.006" length="0.0960468636" />
      </geometry>
      <material name="leg" />
    </visual>
    <collision name="LH_tibia_link_collision">
      <origin xyz="0.03 0 -0.0375" rpy="0 -0.674740942 0" />
      <geometry>
        <cylinder radius="0.006" length="0.0960468636" />
      </geometry>
    </collision>
    <visual name="LH_foot_visual">
      <origin xyz="0.06 0 -0.075" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.012" />
      </geometry>
      <material name="foot" />
    </visual>
    <collision name="LH_foot_collision">
      <origin xyz="0.06 0 -0.075" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.012" />
      </geometry>
    </collision>
  </link>
  <link name="RF_coxa_link">
    <inertial>
      <origin xyz="0.0175 0 0" rpy="0 0 0" />
      <mass value="0.07" />
      <inertia ixx="6.18333333e-06" ixy="0" ixz="0" iyy="1.05058333e-05" iyz="0" izz="9.96916667e-06" />
    </inertial>
    <visual name="RF_coxa_link_visual">
      <origin xyz="0.0175 0 0" rpy="0 0 0" />
      <geometry>
        <box size="0.035 0.022 0.024" />
      </geometry>
      <material name="servo" />
    </visual>
    <collision name="RF_coxa_link_collision">
      <origin xyz="0.0175 0 0" rpy="0 0 0" />
      <geometry>
        <box size="0.035 0.022 0.024" />
      </geometry>
    </collision>
  </link>
  <link name="RF_tibia_link">
    <inertial>
      <origin xyz="0.036 0 -0.045" rpy="0 0 0" />
      <mass value="0.03" />
      <inertia ixx="2.06225271e-05" ixy="0" ixz="1.58812562e-05" iyy="3.3327532e-05" iyz="0" izz="1.34759618e-05" />
    </inertial>
    <visual name="RF_tibia_link_visual">
      <origin xyz="0.03 0 -0.0375" rpy="0 -0.674740942 0" />
      <geometry>
        <cylinder radius="0.006" length="0.0960468636" />
      </geometry>
      <material name="leg" />
    </visual>
    <collision name="RF_tibia_link_collision">
      <origin xyz="0.03 0 -0.0375" rpy="0 -0.674740942 0" />
      <geometry>
        <cylinder radius="0.006" length="0.0960468636" />
      </geometry>
    </collision>
    <visual name="RF_foot_visual">
      <origin xyz="0.06 0 -0.075" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.012" />
      </geometry>
      <material name="foot" />
    </visual>
    <collision name="RF_foot_collision">
      <origin xyz="0.06 0 -0.075" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.012" />
      </geometry>
    </collision>
  </link>
  <link name="RM_coxa_link">
    <inertial>
      <origin xyz="0.0175 0 0" rpy="0 0 0" />
      <mass value="0.07" />
      <inertia ixx="6.18333333e-06" ixy="0" ixz="0" iyy="1.05058333e-05" iyz="0" izz="9.96916667e-06" />
    </inertial>
    <visual name="RM_coxa_link_visual">
      <origin xyz="0.0175 0 0" rpy="0 0 0" />
      <geometry>
        <box size="0.035 0.022 0.024" />
      </geometry>
      <material name="servo" />
    </visual>
    <collision name="RM_coxa_link_collision">
      <origin xyz="0.0175 0 0" rpy="0 0 0" />
      <geometry>
        <box size="0.035 0.022 0.024" />
      </geometry>
    </collision>
  </link>
  <link name="RM_tibia_link">
    <inertial>
      <origin xyz="0.036 0 -0.045" rpy="0 0 0" />
      <mass value="0.03" />
      <inertia ixx="2.06225271e-05" ixy="0" ixz="1.58812562e-05" iyy="3.3327532e-05" iyz="0" izz="1.34759618e-05" />
    </inertial>
    <visual name="RM_tibia_link_visual">
      <origin xyz="0.03 0 -0.0375" rpy="0 -0.674740942 0" />
      <geometry>
        <cylinder radius="0.006" length="0.0960468636" />
      </geometry>
      <material name="leg" />
    </visual>
    <collision name="RM_tibia_link_collision">
      <origin xyz="0.03 0 -0.0375" rpy="0 -0.674740942 0" />
      <geometry>
        <cylinder radius="0.006" length="0.0960468636" />
      </geometry>
    </collision>
    <visual name="RM_foot_visual">
      <origin xyz="0.06 0 -0.075" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.012" />
      </geometry>
      <material name="foot" />
    </visual>
    <collision name="RM_foot_collision">
      <origin xyz="0.06 0 -0.075" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.012" />
      </geometry>
    </collision>
  </link>
  <link name="RH_coxa_link">
    <inertial>
      <origin xyz="0.0175 0 0" rpy="0 0 0" />
      <mass value="0.07" />
      <inertia ixx="6.18333333e-06" ixy="0" ixz="0" iyy="1.05058333e-05" iyz="0" izz="9.96916667e-06" />
    </inertial>
    <visual name="RH_coxa_link_visual">
      <origin xyz="0.0175 0 0" rpy="0 0 0" />
      <geometry>
        <box size="0.035 0.022 0.024" />
      </geometry>
      <material name="servo" />
    </visual>
    <collision name="RH_coxa_link_collision">
      <origin xyz="0.0175 0 0" rpy="0 0 0" />
      <geometry>
        <box size="0.035 0.022 0.024" />
      </geometry>
    </collision>
  </link>
  <link name="RH_tibia_link">
    <inertial>
      <origin xyz="0.036 0 -0.045" rpy="0 0 0" />
      <mass value="0.03" />
      <inertia ixx="2.06225271e-05" ixy="0" ixz="1.58812562e-05" iyy="3.3327532e-05" iyz="0" izz="1.34759618e-05" />
    </inertial>
    <visual name="RH_tibia_link_visual">
      <origin xyz="0.03 0 -0.0375" rpy="0 -0.674740942 0" />
      <geometry>
        <cylinder radius="0.006" length="0.0960468636" />
      </geometry>
      <material name="leg" />
    </visual>
    <collision name="RH_tibia_link_collision">
      <origin xyz="0.03 0 -0.0375" rpy="0 -0.674740942 0" />
      <geometry>
        <cylinder radius="0.006" length="0.0960468636" />
      </geometry>
    </collision>
    <visual name="RH_foot_visual">
      <origin xyz="0.06 0 -0.075" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.012" />
      </geometry>
      <material name="foot" />
    </visual>
    <collision name="RH_foot_collision">
      <origin xyz="0.06 0 -0.075" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.012" />
      </geometry>
    </collision>
  </link>
  <link name="LF_foot" />
  <link name="LM_foot" />
  <link name="LH_foot" />
  <link name="RF_foot" />
  <link name="RM_foot" />
  <link name="RH_foot" />
  <joint name="torso_fixed" type="fixed">
    <parent link="base_link" />
    <child link="torso" />
    <origin xyz="0 0 0" rpy="0 0 0" />
  </joint>
  <joint name="LF_coxa" type="revolute">
    <parent link="base_link" />
    <child link="LF_coxa_link" />
    <origin xyz="0.1 0.055 0" rpy="0 0 1.570796" />
    <axis xyz="0 0 -1" />
    <limit lower="-0.7" upper="0.7" effort="1.2" velocity="3" />
    <dynamics damping="0.4" friction="0.01" />
  </joint>
  <joint name="LF_tibia" type="revolute">
    <parent link="LF_coxa_link" />
    <child link="LF_tibia_link" />
    <origin xyz="0.035 0 0" rpy="0 0 0" />
    <axis xyz="0 -1 0" />
    <limit lower="-0.5" upper="1.3" effort="1.2" velocity="3" />
    <dynamics damping="0.4" friction="0.01" />
  </joint>
  <joint name="LM_coxa" type="revolute">
    <parent link="base_link" />
    <child link="LM_coxa_link" />
    <origin xyz="0 0.065 0" rpy="0 0 1.570796" />
    <axis xyz="0 0 -1" />
    <limit lower="-0.7" upper="0.7" effort="1.2" velocity="3" />
    <dynamics damping="0.4" friction="0.01" />
  </joint>
  <joint name="LM_tibia" type="revolute">
    <parent link="LM_coxa_link" />
    <child link="LM_tibia_link" />
    <origin xyz="0.035 0 0" rpy="0 0 0" />
    <axis xyz="0 -1 0" />
    <limit lower="-0.5" upper="1.3" effort="1.2" velocity="3" />
    <dynamics damping="0.4" friction="0.01" />
  </joint>
  <joint name="LH_coxa" type="revolute">
    <parent link="base_link" />
    <child link="LH_coxa_link" />
    <origin xyz="-0.1 0.055 0" rpy="0 0 1.570796" />
    <axis xyz="0 0 -1" />
    <limit lower="-0.7" upper="0.7" effort="1.2" velocity="3" />
    <dynamics damping="0.4" friction="0.01" />
  </joint>
  <joint name="LH_tibia" type="revolute">
    <parent link="LH_coxa_link" />
    <child link="LH_tibia_link" />
    <origin xyz="0.035 0 0" rpy="0 0 0" />
    <axis xyz="0 -1 0" />
    <limit lower="-0.5" upper="1.3" effort="1.2" velocity="3" />
    <dynamics damping="0.4" friction="0.01" />
  </joint>
  <joint name="RF_coxa" type="revolute">
    <parent link="base_link" />
    <child link="RF_coxa_link" />
    <origin xyz="0.1 -0.055 0" rpy="0 0 -1.570796" />
    <axis xyz="0 0 1" />
    <limit lower="-0.7" upper="0.7" effort="1.2" velocity="3" />
    <dynamics damping="0.4" friction="0.01" />
  </joint>
  <joint name="RF_tibia" type="revolute">
    <parent link="RF_coxa_link" />
    <child link="RF_tibia_link" />
    <origin xyz="0.035 0 0" rpy="0 0 0" />
    <axis xyz="0 -1 0" />
    <limit lower="-0.5" upper="1.3" effort="1.2" velocity="3" />
    <dynamics damping="0.4" friction="0.01" />
  </joint>
  <joint name="RM_coxa" type="revolute">
    <parent link="base_link" />
    <child link="RM_coxa_link" />
    <origin xyz="0 -0.065 0" rpy="0 0 -1.570796" />
    <axis xyz="0 0 1" />
    <limit lower="-0.7" upper="0.7" effort="1.2" velocity="3" />
    <dynamics damping="0.4" friction="0.01" />
  </joint>
  <joint name="RM_tibia" type="revolute">
    <parent link="RM_coxa_link" />
    <child link="RM_tibia_link" />
    <origin xyz="0.035 0 0" rpy="0 0 0" />
    <axis xyz="0 -1 0" />
    <limit lower="-0.5" upper="1.3" effort="1.2" velocity="3" />
    <dynamics damping="0.4" friction="0.01" />
  </joint>
  <joint name="RH_coxa" type="revolute">
    <parent link="base_link" />
    <child link="RH_coxa_link" />
    <origin xyz="-0.1 -0.055 0" rpy="0 0 -1.570796" />
    <axis xyz="0 0 1" />
    <limit lower="-0.7" upper="0.7" effort="1.2" velocity="3" />
    <dynamics damping="0.4" friction="0.01" />
  </joint>
  <joint name="RH_tibia" type="revolute">
    <parent link="RH_coxa_link" />
    <child link="RH_tibia_link" />
    <origin xyz="0.035 0 0" rpy="0 0 0" />
    <axis xyz="0 -1 0" />
    <limit lower="-0.5" upper="1.3" effort="1.2" velocity="3" />
    <dynamics damping="0.4" friction="0.01" />
  </joint>
  <joint name="LF_foot_fixed" type="fixed">
    <parent link="LF_tibia_link" />
    <child link="LF_foot" />
    <origin xyz="0.06 0 -0.075" rpy="0 0 0" />
  </joint>
  <joint name="LM_foot_fixed" type="fixed">
    <parent link="LM_tibia_link" />
    <child link="LM_foot" />
    <origin xyz="0.06 0 -0.075" rpy="0 0 0" />
  </joint>
  <joint name="LH_foot_fixed" type="fixed">
    <parent link="LH_tibia_link" />
    <child link="LH_foot" />
    <origin xyz="0.06 0 -0.075" rpy="0 0 0" />
  </joint>
  <joint name="RF_foot_fixed" type="fixed">
    <parent link="RF_tibia_link" />
    <child link="RF_foot" />
    <origin xyz="0.06 0 -0.075" rpy="0 0 0" />
  </joint>
  <joint name="RM_foot_fixed" type="fixed">
    <parent link="RM_tibia_link" />
    <child link="RM_foot" />
    <origin xyz="0.06 0 -0.075" rpy="0 0 0" />
  </joint>
  <joint name="RH_foot_fixed" type="fixed">
    <parent link="RH_tibia_link" />
    <child link="RH_foot" />
    <origin xyz="0.06 0 -0.075" rpy="0 0 0" />
  </joint>
</robot>
