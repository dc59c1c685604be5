# Bundled obstacle scenarios (docs/method.md, "Obstacles"; docs/results.md,
# "Obstacles"): the robot avoids moving and static objects with the paper's
# method while it avoids itself, and both hands hold targets.
#   sca batch models/asimo/obstacles.yaml --out out/obstacles
#   sca batch models/asimo/obstacles.yaml --controller none --out out/obstacles-none
robot: .
controller: nullspace-task-interval
backend: ssl
dt: 0.005
duration: 6.0
reach_tolerance: 0.001
episodes:
  # A ball (12 cm) crossing the workspace right to left at 1 m/s through the
  # place where the hands hold their targets.
  - name: ball
    targets:
      - {t: 0.0, effector: l_hand, position: [0.35, 0.15, 0.95]}
      - {t: 0.0, effector: r_hand, position: [0.35, -0.15, 0.95]}
    obstacles:
      - name: ball
        sphere: {centre: [0.38, -1.0, 1.0], radius: 0.06}
        waypoints: [{t: 1.5, offset: [0, 0, 0]}, {t: 3.5, offset: [0, 2.0, 0]}]
  # A person's forearm (a capsule) sweeping in front of the chest at 0.5 m/s
  # while both hands hold targets.
  - name: forearm
    targets:
      - {t: 0.0, effector: l_hand, position: [0.35, 0.15, 0.95]}
      - {t: 0.0, effector: r_hand, position: [0.35, -0.15, 0.95]}
    obstacles:
      - name: forearm
        capsule: {p0: [0.30, 0.7, 0.97], p1: [0.58, 0.7, 0.97], radius: 0.04}
        waypoints: [{t: 1.5, offset: [0, 0, 0]}, {t: 4.3, offset: [0, -1.4, 0]}]
  # A table top in front of the hips (a row of capsules, 4 cm thick, its near
  # edge 2 cm from the resting hands) and targets above it: the hands must
  # rise over the near edge. The straight way there runs through the edge.
  - name: table
    targets:
      - {t: 0.0, effector: l_hand, position: [0.48, 0.20, 0.78]}
      - {t: 0.0, effector: r_hand, position: [0.48, -0.20, 0.78]}
    obstacles:
      - name: table
        capsule: {p0: [0.36, -0.5, 0.62], p1: [0.36, 0.5, 0.62], radius: 0.02}
      - name: table-2
        capsule: {p0: [0.40, -0.5, 0.62], p1: [0.40, 0.5, 0.62], radius: 0.02}
      - name: table-3
        capsule: {p0: [0.44, -0.5, 0.62], p1: [0.44, 0.5, 0.62], radius: 0.02}
      - name: table-4
        capsule: {p0: [0.48, -0.5, 0.62], p1: [0.48, 0.5, 0.62], radius: 0.02}
      - name: table-5
        capsule: {p0: [0.52, -0.5, 0.62], p1: [0.52, 0.5, 0.62], radius: 0.02}
      - name: table-6
        capsule: {p0: [0.56, -0.5, 0.62], p1: [0.56, 0.5, 0.62], radius: 0.02}
      - name: table-7
        capsule: {p0: [0.60, -0.5, 0.62], p1: [0.60, 0.5, 0.62], radius: 0.02}
  # A box as a depth sensor sees it: 3,202 points on its surface (box-points.ply,
  # a 0.2 x 0.3 x 0.2 m box in front of the chest), each a sphere of 1 cm; the
  # hands reach over its front edge to targets above its top.
  - name: box-points
    targets:
      - {t: 0.0, effector: l_hand, position: [0.52, 0.10, 1.18]}
      - {t: 0.0, effector: r_hand, position: [0.52, -0.10, 1.18]}
    obstacles:
      - name: box
        points: {file: box-points.ply, radius: 0.01}
  # A moving target: the left hand follows a target that travels around the
  # front of the body from the left side to the right (a new position every
  # 0.1 s), the right hand holds still.
  - name: moving-target
    duration: 8.0
    targets:
      - {t: 0.0, effector: l_hand, position: [0.3200, 0.3500, 0.9000]}
      - {t: 0.1, effector: l_hand, position: [0.3242, 0.3495, 0.9079]}
      - {t: 0.2, effector: l_hand, position: [0.3284, 0.3481, 0.9157]}
      - {t: 0.3, effector: l_hand, position: [0.3325, 0.3457, 0.9235]}
      - {t: 0.4, effector: l_hand, position: [0.3366, 0.3424, 0.9312]}
      - {t: 0.5, effector: l_hand, position: [0.3407, 0.3381, 0.9388]}
      - {t: 0.6, effector: l_hand, position: [0.3447, 0.3329, 0.9464]}
      - {t: 0.7, effector: l_hand, position: [0.3487, 0.3268, 0.9538]}
      - {t: 0.8, effector: l_hand, position: [0.3525, 0.3197, 0.9610]}
      - {t: 0.9, effector: l_hand, position: [0.3563, 0.3119, 0.9681]}
      - {t: 1.0, effector: l_hand, position: [0.3600, 0.3031, 0.9750]}
      - {t: 1.1, effector: l_hand, position: [0.3636, 0.2935, 0.9817]}
      - {t: 1.2, effector: l_hand, position: [0.3670, 0.2832, 0.9882]}
      - {t: 1.3, effector: l_hand, position: [0.3703, 0.2720, 0.9944]}
      - {t: 1.4, effector: l_hand, position: [0.3735, 0.2601, 1.0004]}
      - {t: 1.5, effector: l_hand, position: [0.3766, 0.2475, 1.0061]}
      - {t: 1.6, effector: l_hand, position: [0.3795, 0.2342, 1.0115]}
      - {t: 1.7, effector: l_hand, position: [0.3822, 0.2203, 1.0166]}
      - {t: 1.8, effector: l_hand, position: [0.3847, 0.2057, 1.0214]}
      - {t: 1.9, effector: l_hand, position: [0.3871, 0.1906, 1.0258]}
      - {t: 2.0, effector: l_hand, position: [0.3893, 0.1750, 1.0299]}
      - {t: 2.1, effector: l_hand, position: [0.3913, 0.1589, 1.0337]}
      - {t: 2.2, effector: l_hand, position: [0.3931, 0.1424, 1.0370]}
      - {t: 2.3, effector: l_hand, position: [0.3947, 0.1254, 1.0400]}
      - {t: 2.4, effector: l_hand, position: [0.3961, 0.1082, 1.0427]}
      - {t: 2.5, effector: l_hand, position: [0.3973, 0.0906, 1.0449]}
      - {t: 2.6, effector: l_hand, position: [0.3983, 0.0728, 1.0467]}
      - {t: 2.7, effector: l_hand, position: [0.3990, 0.0548, 1.0482]}
      - {t: 2.8, effector: l_hand, position: [0.3996, 0.0366, 1.0492]}
      - {t: 2.9, effector: l_hand, position: [0.3999, 0.0183, 1.0498]}
      - {t: 3.0, effector: l_hand, position: [0.4000, 0.0000, 1.0500]}
      - {t: 3.1, effector: l_hand, position: [0.3999, -0.0183, 1.0498]}
      - {t: 3.2, effector: l_hand, position: [0.3996, -0.0366, 1.0492]}
      - {t: 3.3, effector: l_hand, position: [0.3990, -0.0548, 1.0482]}
      - {t: 3.4, effector: l_hand, position: [0.3983, -0.0728, 1.0467]}
      - {t: 3.5, effector: l_hand, position: [0.3973, -0.0906, 1.0449]}
      - {t: 3.6, effector: l_hand, position: [0.3961, -0.1082, 1.0427]}
      - {t: 3.7, effector: l_hand, position: [0.3947, -0.1254, 1.0400]}
      - {t: 3.8, effector: l_hand, position: [0.3931, -0.1424, 1.0370]}
      - {t: 3.9, effector: l_hand, position: [0.3913, -0.1589, 1.0337]}
      - {t: 4.0, effector: l_hand, position: [0.3893, -0.1750, 1.0299]}
      - {t: 4.1, effector: l_hand, position: [0.3871, -0.1906, 1.0258]}
      - {t: 4.2, effector: l_hand, position: [0.3847, -0.2057, 1.0214]}
      - {t: 4.3, effector: l_hand, position: [0.3822, -0.2203, 1.0166]}
      - {t: 4.4, effector: l_hand, position: [0.3795, -0.2342, 1.0115]}
      - {t: 4.5, effector: l_hand, position: [0.3766, -0.2475, 1.0061]}
      - {t: 4.6, effector: l_hand, position: [0.3735, -0.2601, 1.0004]}
      - {t: 4.7, effector: l_hand, position: [0.3703, -0.2720, 0.9944]}
      - {t: 4.8, effector: l_hand, position: [0.3670, -0.2832, 0.9882]}
      - {t: 4.9, effector: l_hand, position: [0.3636, -0.2935, 0.9817]}
      - {t: 5.0, effector: l_hand, position: [0.3600, -0.3031, 0.9750]}
      - {t: 5.1, effector: l_hand, position: [0.3563, -0.3119, 0.9681]}
      - {t: 5.2, effector: l_hand, position: [0.3525, -0.3197, 0.9610]}
      - {t: 5.3, effector: l_hand, position: [0.3487, -0.3268, 0.9538]}
      - {t: 5.4, effector: l_hand, position: [0.3447, -0.3329, 0.9464]}
      - {t: 5.5, effector: l_hand, position: [0.3407, -0.3381, 0.9388]}
      - {t: 5.6, effector: l_hand, position: [0.3366, -0.3424, 0.9312]}
      - {t: 5.7, effector: l_hand, position: [0.3325, -0.3457, 0.9235]}
      - {t: 5.8, effector: l_hand, position: [0.3284, -0.3481, 0.9157]}
      - {t: 5.9, effector: l_hand, position: [0.3242, -0.3495, 0.9079]}
      - {t: 6.0, effector: l_hand, position: [0.3200, -0.3500, 0.9000]}
