links:
  torso:
    coarse: {type: capsule, p0: [0, 0, 0.05], p1: [0, 0, 0.35], radius: 0.15}
    fine:
      - {type: capsule, p0: [0, 0, 0.1], p1: [0, 0, 0.3], radius: 0.1, name: chest}
      - {type: sphere, center: [0, 0, 0.2], radius: 0.12}
  head:
    coarse: {type: sphere, center: [0, 0, 0.04], radius: 0.12}
  l_hand:
    coarse: {type: sphere, center: [0, 0, 0], radius: 0.05}
exclude_pairs:
  - [torso, head]
  - [l_hand, head]
