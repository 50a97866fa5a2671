<?xml version="1.0"?>
<!-- Lola, TUM's 1.8 m, ~58 kg biped: the kinematic tree of hurdle's simulation.
     Joint set and hardware joint limits as published (right side; the left side is mirrored;
     software limits are applied 5 degrees inside by the code).
     ESTIMATES: every link length, mass and centre of mass below is an estimate for a 1.8 m,
     58 kg robot (Lola's are not published), scaled from a comparable humanoid.
     Arm joint limits are estimates too. Frames: x forward, y left, z up at zero angles. -->
<robot name="lola">
  <!-- Floating base: the pelvis, origin midway between the hip joints. -->
  <link name="pelvis">
    <inertial><origin xyz="0 0 0.05" rpy="0 0 0"/><mass value="8.0"/><inertia ixx="0.008" ixy="0" ixz="0" iyy="0.008" iyz="0" izz="0.008"/></inertial>
  </link>
  <!-- Pelvis joints between the pelvis and the upper body. -->
  <link name="pelvis_rotation_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.5"/><inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.0005"/></inertial>
  </link>
  <joint name="pelvis_rotation" type="revolute">
    <parent link="pelvis"/><child link="pelvis_rotation_link"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.338593875" upper="0.338593875" effort="200" velocity="6"/>
  </joint>
  <link name="torso">
    <inertial><origin xyz="0 0 0.22" rpy="0 0 0"/><mass value="16.0"/><inertia ixx="0.016" ixy="0" ixz="0" iyy="0.016" iyz="0" izz="0.016"/></inertial>
  </link>
  <joint name="pelvis_adduction" type="revolute">
    <parent link="pelvis_rotation_link"/><child link="torso"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.263544717" upper="0.256563400" effort="200" velocity="6"/>
  </joint>
  <!-- Head: pan and tilt (axis -y: positive tilts the head up); the camera looks 33 deg down. -->
  <link name="head_pan_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.3"/><inertia ixx="0.0003" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.0003"/></inertial>
  </link>
  <joint name="head_pan" type="revolute">
    <parent link="torso"/><child link="head_pan_link"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1.972222055" upper="1.972222055" effort="200" velocity="6"/>
  </joint>
  <link name="head">
    <inertial><origin xyz="0.02 0 0.08" rpy="0 0 0"/><mass value="2.7"/><inertia ixx="0.0027" ixy="0" ixz="0" iyy="0.0027" iyz="0" izz="0.0027"/></inertial>
  </link>
  <joint name="head_tilt" type="revolute">
    <parent link="head_pan_link"/><child link="head"/>
    <origin xyz="0 0 0.06" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-0.890117919" upper="0.191986218" effort="200" velocity="6"/>
  </joint>
  <link name="head_camera"/>
  <joint name="head_camera_mount" type="fixed">
    <parent link="head"/><child link="head_camera"/>
    <origin xyz="0.09 0 0.1" rpy="-2.146754980 0.000000000 -1.570796327"/>
  </joint>
  <!-- left arm (limits are estimates). -->
  <link name="left_shoulder_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.5"/><inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.0005"/></inertial>
  </link>
  <joint name="left_shoulder_flexion" type="revolute">
    <parent link="torso"/><child link="left_shoulder_link"/>
    <origin xyz="0 0.27 0.4" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.094395102" upper="1.047197551" effort="200" velocity="6"/>
  </joint>
  <link name="left_upper_arm">
    <inertial><origin xyz="0 0 -0.13" rpy="0 0 0"/><mass value="1.5"/><inertia ixx="0.0015" ixy="0" ixz="0" iyy="0.0015" iyz="0" izz="0.0015"/></inertial>
  </link>
  <joint name="left_shoulder_adduction" type="revolute">
    <parent link="left_shoulder_link"/><child link="left_upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.174532925" upper="1.570796327" effort="200" velocity="6"/>
  </joint>
  <link name="left_lower_arm">
    <inertial><origin xyz="0 0 -0.13" rpy="0 0 0"/><mass value="1.0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <joint name="left_elbow" type="revolute">
    <parent link="left_upper_arm"/><child link="left_lower_arm"/>
    <origin xyz="0 0 -0.28" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.268928028" upper="0.000000000" effort="200" velocity="6"/>
  </joint>
  <!-- right arm (limits are estimates). -->
  <link name="right_shoulder_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.5"/><inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.0005"/></inertial>
  </link>
  <joint name="right_shoulder_flexion" type="revolute">
    <parent link="torso"/><child link="right_shoulder_link"/>
    <origin xyz="0 -0.27 0.4" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.094395102" upper="1.047197551" effort="200" velocity="6"/>
  </joint>
  <link name="right_upper_arm">
    <inertial><origin xyz="0 0 -0.13" rpy="0 0 0"/><mass value="1.5"/><inertia ixx="0.0015" ixy="0" ixz="0" iyy="0.0015" iyz="0" izz="0.0015"/></inertial>
  </link>
  <joint name="right_shoulder_adduction" type="revolute">
    <parent link="right_shoulder_link"/><child link="right_upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-1.570796327" upper="0.174532925" effort="200" velocity="6"/>
  </joint>
  <link name="right_lower_arm">
    <inertial><origin xyz="0 0 -0.13" rpy="0 0 0"/><mass value="1.0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <joint name="right_elbow" type="revolute">
    <parent link="right_upper_arm"/><child link="right_lower_arm"/>
    <origin xyz="0 0 -0.28" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.268928028" upper="0.000000000" effort="200" velocity="6"/>
  </joint>
  <!-- left leg: hip rotation, adduction, flexion; knee; ankle flexion, adduction; toe. -->
  <link name="left_hip_rotation_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.5"/><inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.0005"/></inertial>
  </link>
  <joint name="left_hip_rotation" type="revolute">
    <parent link="pelvis"/><child link="left_hip_rotation_link"/>
    <origin xyz="0 0.09 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.431096325" upper="0.455530935" effort="200" velocity="6"/>
  </joint>
  <link name="left_hip_adduction_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.5"/><inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.0005"/></inertial>
  </link>
  <joint name="left_hip_adduction" type="revolute">
    <parent link="left_hip_rotation_link"/><child link="left_hip_adduction_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.705113018" upper="0.602138592" effort="200" velocity="6"/>
  </joint>
  <link name="left_thigh">
    <inertial><origin xyz="0 0 -0.18" rpy="0 0 0"/><mass value="6.0"/><inertia ixx="0.006" ixy="0" ixz="0" iyy="0.006" iyz="0" izz="0.006"/></inertial>
  </link>
  <joint name="left_hip_flexion" type="revolute">
    <parent link="left_hip_adduction_link"/><child link="left_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1.605702912" upper="0.783652834" effort="200" velocity="6"/>
  </joint>
  <link name="left_shank">
    <inertial><origin xyz="0 0 -0.16" rpy="0 0 0"/><mass value="3.5"/><inertia ixx="0.0035" ixy="0" ixz="0" iyy="0.0035" iyz="0" izz="0.0035"/></inertial>
  </link>
  <joint name="left_knee" type="revolute">
    <parent link="left_thigh"/><child link="left_shank"/>
    <origin xyz="0 0 -0.42" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.078539816" upper="2.094395102" effort="200" velocity="6"/>
  </joint>
  <link name="left_ankle_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.3"/><inertia ixx="0.0003" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.0003"/></inertial>
  </link>
  <joint name="left_ankle_flexion" type="revolute">
    <parent link="left_shank"/><child link="left_ankle_link"/>
    <origin xyz="0 0 -0.4" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.855211333" upper="0.764454212" effort="200" velocity="6"/>
  </joint>
  <link name="left_foot">
    <inertial><origin xyz="0.01 0 -0.06" rpy="0 0 0"/><mass value="1.4"/><inertia ixx="0.0014" ixy="0" ixz="0" iyy="0.0014" iyz="0" izz="0.0014"/></inertial>
  </link>
  <joint name="left_ankle_adduction" type="revolute">
    <parent link="left_ankle_link"/><child link="left_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.417133691" upper="0.410152374" effort="200" velocity="6"/>
  </joint>
  <link name="left_toes">
    <inertial><origin xyz="0.02 0 -0.01" rpy="0 0 0"/><mass value="0.2"/><inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0002"/></inertial>
  </link>
  <joint name="left_toe" type="revolute">
    <parent link="left_foot"/><child link="left_toes"/>
    <origin xyz="0.07 0 -0.08" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.863937980" upper="0.249582083" effort="200" velocity="6"/>
  </joint>
  <link name="left_sole"/>
  <joint name="left_sole_frame" type="fixed">
    <parent link="left_foot"/><child link="left_sole"/>
    <origin xyz="0 0 -0.1" rpy="0.000000000 0.000000000 0.000000000"/>
  </joint>
  <!-- right leg: hip rotation, adduction, flexion; knee; ankle flexion, adduction; toe. -->
  <link name="right_hip_rotation_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.5"/><inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.0005"/></inertial>
  </link>
  <joint name="right_hip_rotation" type="revolute">
    <parent link="pelvis"/><child link="right_hip_rotation_link"/>
    <origin xyz="0 -0.09 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.455530935" upper="0.431096325" effort="200" velocity="6"/>
  </joint>
  <link name="right_hip_adduction_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.5"/><inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.0005"/></inertial>
  </link>
  <joint name="right_hip_adduction" type="revolute">
    <parent link="right_hip_rotation_link"/><child link="right_hip_adduction_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.602138592" upper="0.705113018" effort="200" velocity="6"/>
  </joint>
  <link name="right_thigh">
    <inertial><origin xyz="0 0 -0.18" rpy="0 0 0"/><mass value="6.0"/><inertia ixx="0.006" ixy="0" ixz="0" iyy="0.006" iyz="0" izz="0.006"/></inertial>
  </link>
  <joint name="right_hip_flexion" type="revolute">
    <parent link="right_hip_adduction_link"/><child link="right_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1.605702912" upper="0.783652834" effort="200" velocity="6"/>
  </joint>
  <link name="right_shank">
    <inertial><origin xyz="0 0 -0.16" rpy="0 0 0"/><mass value="3.5"/><inertia ixx="0.0035" ixy="0" ixz="0" iyy="0.0035" iyz="0" izz="0.0035"/></inertial>
  </link>
  <joint name="right_knee" type="revolute">
    <parent link="right_thigh"/><child link="right_shank"/>
    <origin xyz="0 0 -0.42" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.078539816" upper="2.094395102" effort="200" velocity="6"/>
  </joint>
  <link name="right_ankle_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.3"/><inertia ixx="0.0003" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.0003"/></inertial>
  </link>
  <joint name="right_ankle_flexion" type="revolute">
    <parent link="right_shank"/><child link="right_ankle_link"/>
    <origin xyz="0 0 -0.4" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.855211333" upper="0.764454212" effort="200" velocity="6"/>
  </joint>
  <link name="right_foot">
    <inertial><origin xyz="0.01 0 -0.06" rpy="0 0 0"/><mass value="1.4"/><inertia ixx="0.0014" ixy="0" ixz="0" iyy="0.0014" iyz="0" izz="0.0014"/></inertial>
  </link>
  <joint name="right_ankle_adduction" type="revolute">
    <parent link="right_ankle_link"/><child link="right_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.410152374" upper="0.417133691" effort="200" velocity="6"/>
  </joint>
  <link name="right_toes">
    <inertial><origin xyz="0.02 0 -0.01" rpy="0 0 0"/><mass value="0.2"/><inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0002"/></inertial>
  </link>
  <joint name="right_toe" type="revolute">
    <parent link="right_foot"/><child link="right_toes"/>
    <origin xyz="0.07 0 -0.08" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.863937980" upper="0.249582083" effort="200" velocity="6"/>
  </joint>
  <link name="right_sole"/>
  <joint name="right_sole_frame" type="fixed">
    <parent link="right_foot"/><child link="right_sole"/>
    <origin xyz="0 0 -0.1" rpy="0.000000000 0.000000000 0.000000000"/>
  </joint>
</robot>
