# A moving target that the left hand follows around the body: up in front of
# the left shoulder, across the chest to the right, down and back, two laps
# of 7 s (up to 0.45 m/s), then it holds. The straight line across the chest
# runs through the torso's yellow zone: the hand gives way there (eq. 10)
# and follows again after it. Compare with --controller none.
robot: .
duration: 16.0
episodes:
  - name: follow
    targets:
      - t: 0.0
        effector: l_hand
        path:
          - {t: 0.0, position: [0.30, 0.30, 0.80]}
          - {t: 2.0, position: [0.32, 0.25, 1.10]}
          - {t: 4.5, position: [0.30, -0.20, 1.05]}
          - {t: 6.0, position: [0.30, -0.15, 0.85]}
          - {t: 7.0, position: [0.30, 0.30, 0.80]}
          - {t: 9.0, position: [0.32, 0.25, 1.10]}
          - {t: 11.5, position: [0.30, -0.20, 1.05]}
          - {t: 13.0, position: [0.30, -0.15, 0.85]}
          - {t: 14.0, position: [0.30, 0.30, 0.80]}
