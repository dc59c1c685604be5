<?xml version="1.0"?>
<!-- An ASIMO-class humanoid written for sca from ASIMO's public dimensions
     (height 1.30 m, width 0.45 m; upper arm 0.23 m, forearm 0.22 m, thigh and
     shin 0.30 m each). Kinematics only: the collision geometry (capsules and
     spheres) lives in asimo.collision.yaml. World frame: x forward, y left,
     z up; the feet stand on z = 0 at q = 0.
     Link frames: pitch axes are y, roll axes x, yaw axes z. The hand link's
     origin is the palm centre, 0.08 m beyond the wrist, on the wrist yaw axis. -->
<robot name="asimo">
  <!-- virtual base DOFs (section IV of the paper): walking x, y, yaw on the ground, then body height, pitch and roll at the hip -->
  <link name="world"/>
  <link name="base_x_link"/>
  <joint name="base_x" type="prismatic">
    <parent link="world"/>
    <child link="base_x_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-10" upper="10" effort="100" velocity="0.3"/>
  </joint>
  <link name="base_y_link"/>
  <joint name="base_y" type="prismatic">
    <parent link="base_x_link"/>
    <child link="base_y_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-10" upper="10" effort="100" velocity="0.3"/>
  </joint>
  <link name="base_yaw_link"/>
  <joint name="base_yaw" type="revolute">
    <parent link="base_y_link"/>
    <child link="base_yaw_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="0.5"/>
  </joint>
  <link name="base_z_link"/>
  <joint name="base_z" type="prismatic">
    <parent link="base_yaw_link"/>
    <child link="base_z_link"/>
    <origin xyz="0 0 0.69" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.05" upper="0.02" effort="100" velocity="0.1"/>
  </joint>
  <link name="base_pitch_link"/>
  <joint name="base_pitch" type="revolute">
    <parent link="base_z_link"/>
    <child link="base_pitch_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.2" upper="0.3" effort="100" velocity="0.3"/>
  </joint>
  <link name="pelvis"/>
  <joint name="base_roll" type="revolute">
    <parent link="base_pitch_link"/>
    <child link="pelvis"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.1" upper="0.1" effort="100" velocity="0.2"/>
  </joint>

  <!-- left leg: hip pitch (virtual leg DOF), knee and ankle fixed -->
  <link name="l_thigh"/>
  <joint name="l_hip_pitch" type="revolute">
    <parent link="pelvis"/>
    <child link="l_thigh"/>
    <origin xyz="0 0.09 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.4" upper="0.4" effort="100" velocity="1"/>
  </joint>
  <link name="l_shin"/>
  <joint name="l_knee" type="fixed">
    <parent link="l_thigh"/>
    <child link="l_shin"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
  </joint>
  <link name="l_foot"/>
  <joint name="l_ankle" type="fixed">
    <parent link="l_shin"/>
    <child link="l_foot"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
  </joint>

  <!-- right leg: hip pitch (virtual leg DOF), knee and ankle fixed -->
  <link name="r_thigh"/>
  <joint name="r_hip_pitch" type="revolute">
    <parent link="pelvis"/>
    <child link="r_thigh"/>
    <origin xyz="0 -0.09 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.4" upper="0.4" effort="100" velocity="1"/>
  </joint>
  <link name="r_shin"/>
  <joint name="r_knee" type="fixed">
    <parent link="r_thigh"/>
    <child link="r_shin"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
  </joint>
  <link name="r_foot"/>
  <joint name="r_ankle" type="fixed">
    <parent link="r_shin"/>
    <child link="r_foot"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
  </joint>

  <!-- trunk and head -->
  <link name="torso"/>
  <joint name="waist_yaw" type="revolute">
    <parent link="pelvis"/>
    <child link="torso"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="100" velocity="1"/>
  </joint>
  <link name="neck_link"/>
  <joint name="neck_yaw" type="revolute">
    <parent link="torso"/>
    <child link="neck_link"/>
    <origin xyz="0 0 0.31" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="1.5" effort="100" velocity="2"/>
  </joint>
  <link name="head"/>
  <joint name="neck_pitch" type="revolute">
    <parent link="neck_link"/>
    <child link="head"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.3" upper="0.5" effort="100" velocity="2"/>
  </joint>

  <!-- left arm, 5 DOF; the right arm mirrors the roll/yaw axes so both arms share limits and rest values -->
  <link name="l_shoulder_pitch_link"/>
  <joint name="l_shoulder_pitch" type="revolute">
    <parent link="torso"/>
    <child link="l_shoulder_pitch_link"/>
    <origin xyz="0 0.19 0.26" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="1" effort="100" velocity="3"/>
  </joint>
  <link name="l_shoulder_roll_link"/>
  <joint name="l_shoulder_roll" type="revolute">
    <parent link="l_shoulder_pitch_link"/>
    <child link="l_shoulder_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="1.9" effort="100" velocity="3"/>
  </joint>
  <link name="l_upper_arm"/>
  <joint name="l_shoulder_yaw" type="revolute">
    <parent link="l_shoulder_roll_link"/>
    <child link="l_upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.6" upper="1.6" effort="100" velocity="3"/>
  </joint>
  <link name="l_forearm"/>
  <joint name="l_elbow_pitch" type="revolute">
    <parent link="l_upper_arm"/>
    <child link="l_forearm"/>
    <origin xyz="0 0 -0.23" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="0" effort="100" velocity="3"/>
  </joint>
  <link name="l_hand"/>
  <joint name="l_wrist_yaw" type="revolute">
    <parent link="l_forearm"/>
    <child link="l_hand"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.6" upper="1.6" effort="100" velocity="3"/>
  </joint>

  <!-- right arm, 5 DOF; the right arm mirrors the roll/yaw axes so both arms share limits and rest values -->
  <link name="r_shoulder_pitch_link"/>
  <joint name="r_shoulder_pitch" type="revolute">
    <parent link="torso"/>
    <child link="r_shoulder_pitch_link"/>
    <origin xyz="0 -0.19 0.26" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="1" effort="100" velocity="3"/>
  </joint>
  <link name="r_shoulder_roll_link"/>
  <joint name="r_shoulder_roll" type="revolute">
    <parent link="r_shoulder_pitch_link"/>
    <child link="r_shoulder_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.6" upper="1.9" effort="100" velocity="3"/>
  </joint>
  <link name="r_upper_arm"/>
  <joint name="r_shoulder_yaw" type="revolute">
    <parent link="r_shoulder_roll_link"/>
    <child link="r_upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-1.6" upper="1.6" effort="100" velocity="3"/>
  </joint>
  <link name="r_forearm"/>
  <joint name="r_elbow_pitch" type="revolute">
    <parent link="r_upper_arm"/>
    <child link="r_forearm"/>
    <origin xyz="0 0 -0.23" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="0" effort="100" velocity="3"/>
  </joint>
  <link name="r_hand"/>
  <joint name="r_wrist_yaw" type="revolute">
    <parent link="r_forearm"/>
    <child link="r_hand"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-1.6" upper="1.6" effort="100" velocity="3"/>
  </joint>
</robot>
