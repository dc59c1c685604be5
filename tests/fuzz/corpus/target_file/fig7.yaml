# Fig. 7 of the paper: a left-hand target inside the torso. The hand holds
# outside the red zone, the robot walks; the right hand gets a target later.
robot: .
controller: nullspace-task-interval
backend: ssl
dt: 0.005
duration: 10.0
reach_tolerance: 0.001
episodes:
  - name: fig7
    targets:
      - {t: 0.0, effector: l_hand, position: [0.0, 0.1, 1.0]}
      - {t: 4.0, effector: r_hand, position: [0.3, -0.3, 0.8]}
