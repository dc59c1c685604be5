# The ASIMO-class model as sca loads it (control::loadRobot).
name: asimo
urdf: asimo.urdf
collision: asimo.collision.yaml
effectors:
  - {name: l_tip, link: l_hand, xyz: [0.0, 0.01, -0.1]}
  - r_hand
# The paper's virtual walking DOFs: locked unless the walking threshold is exceeded.
walking_joints: [base_x, base_y, base_yaw]
# Frozen in the red zone (emergency stop): trunk, head and both arms.
upper_body_joints: [waist_yaw, neck_yaw, neck_pitch,
                    l_shoulder_pitch, l_shoulder_roll, l_shoulder_yaw, l_elbow_pitch, l_wrist_yaw,
                    r_shoulder_pitch, r_shoulder_roll, r_shoulder_yaw, r_elbow_pitch, r_wrist_yaw]
# Default joint centre (eq. 4): arms hanging slightly forward and out, elbows bent.
rest_posture: {l_shoulder_pitch: -0.2, l_shoulder_roll: 0.35, l_elbow_pitch: -0.6,
               r_shoulder_pitch: -0.2, r_shoulder_roll: 0.35, r_elbow_pitch: -0.6}
# Diagonal of W (eq. 4); unnamed joints weigh 1. The virtual leg/base DOFs are
# expensive so the arms do the work.
weights: {base_x: 10, base_y: 10, base_yaw: 10, base_z: 5, base_pitch: 5, base_roll: 5,
          l_hip_pitch: 5, r_hip_pitch: 5, waist_yaw: 2}
