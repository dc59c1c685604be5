robot: .
controller: gradient-nullspace
backend: fcl
dt: 0.01
duration: 1.0
query_radius: 0.2
params: {warning_zone: 0.1, yellow_zone: 0.05, red_zone: 0.003, k: 0.5}
episodes:
  - name: a
    start: {l_elbow_pitch: -1.0}
    targets:
      - {t: 0.0, effector: l_hand, position: [0.3, 0.2, 1.0]}
      - {t: 0.5, effector: r_hand, position: [0.3, -0.2, 1.0]}
  - targets:
      - {t: 0.1, effector: r_hand, position: [0.2, -0.3, 0.9]}
random: {n: 2, seed: 7, clearance: 0.02, duration: 0.5}
