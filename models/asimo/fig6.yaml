# Fig. 6 of the paper: the left hand moves from the rest posture up across
# the front of the body to a target in front of the right shoulder; the
# straight path crosses the yellow zone of the torso (start and target outside
# it). Compare: sca run models/asimo/fig6.yaml --controller none --out DIR.
robot: .
controller: nullspace-task-interval
backend: ssl
dt: 0.005
duration: 6.0
reach_tolerance: 0.001
episodes:
  - name: fig6
    targets:
      - {t: 0.0, effector: l_hand, position: [0.38, -0.25, 1.20]}
