# Fig. 6 of the paper: a left-hand move whose straight path brings the forearm
# into the yellow zone of the torso and head (start and target outside it).
robot: .
controller: nullspace-task-interval
backend: ssl
dt: 0.005
duration: 6.0
reach_tolerance: 0.001
episodes:
  - name: fig6
    targets:
      - {t: 0.0, effector: l_hand, position: [-0.1526, 0.0615, 1.3824]}
