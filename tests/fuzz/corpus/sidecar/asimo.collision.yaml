# Collision model of the ASIMO-class humanoid (section II of the paper): every
# segment is a sphere-swept line (capsule) or a sphere, in two layers.
#   coarse: one primitive per segment, encloses all fine primitives of that
#           segment (tests/control/test_asimo_model.cpp proves it)
#   fine:   up to 10 primitives for the upper-body segments; segments without
#           a fine list use their coarse primitive in the fine pass.
# Coordinates in the link frame [m] (see asimo.urdf): the arm and leg frames
# sit at their proximal joint with the segment along -z; the hand frame is at
# the palm centre, the wrist 0.08 m above it (+z).
links:
  pelvis:
    coarse: {type: capsule, p0: [0, -0.05, 0.02], p1: [0, 0.05, 0.02], radius: 0.10}
  l_thigh:
    coarse: {type: capsule, p0: [0, 0, -0.03], p1: [0, 0, -0.27], radius: 0.07}
  r_thigh:
    coarse: {type: capsule, p0: [0, 0, -0.03], p1: [0, 0, -0.27], radius: 0.07}
  l_shin:
    coarse: {type: capsule, p0: [0, 0, -0.03], p1: [0, 0, -0.27], radius: 0.06}
  r_shin:
    coarse: {type: capsule, p0: [0, 0, -0.03], p1: [0, 0, -0.27], radius: 0.06}
  l_foot:
    coarse: {type: capsule, p0: [-0.04, 0, -0.05], p1: [0.12, 0, -0.05], radius: 0.04}
  r_foot:
    coarse: {type: capsule, p0: [-0.04, 0, -0.05], p1: [0.12, 0, -0.05], radius: 0.04}
  torso:
    coarse: {type: capsule, p0: [-0.03, 0, 0.08], p1: [-0.03, 0, 0.22], radius: 0.235}
    fine:
      - {type: capsule, p0: [0, 0, 0.02], p1: [0, 0, 0.10], radius: 0.11, name: abdomen}
      - {type: capsule, p0: [0.01, -0.05, 0.20], p1: [0.01, 0.05, 0.20], radius: 0.11, name: chest}
      - {type: capsule, p0: [0, -0.15, 0.27], p1: [0, 0.15, 0.27], radius: 0.07, name: shoulders}
      - {type: capsule, p0: [-0.13, 0.06, 0.08], p1: [-0.13, 0.06, 0.26], radius: 0.08, name: backpack_left}
      - {type: capsule, p0: [-0.13, -0.06, 0.08], p1: [-0.13, -0.06, 0.26], radius: 0.08, name: backpack_right}
  head:
    coarse: {type: sphere, center: [0.01, 0, 0.04], radius: 0.12}
    fine:
      - {type: sphere, center: [0, 0, 0.045], radius: 0.10, name: helmet}
      - {type: capsule, p0: [0.05, -0.04, 0.03], p1: [0.05, 0.04, 0.03], radius: 0.055, name: visor}
  l_upper_arm:
    coarse: {type: capsule, p0: [0, 0, -0.04], p1: [0, 0, -0.20], radius: 0.05}
    fine:
      - {type: capsule, p0: [0, 0, -0.04], p1: [0, 0, -0.20], radius: 0.045, name: upper_arm}
  r_upper_arm:
    coarse: {type: capsule, p0: [0, 0, -0.04], p1: [0, 0, -0.20], radius: 0.05}
    fine:
      - {type: capsule, p0: [0, 0, -0.04], p1: [0, 0, -0.20], radius: 0.045, name: upper_arm}
  l_forearm:
    coarse: {type: capsule, p0: [0, 0, 0], p1: [0, 0, -0.21], radius: 0.05}
    fine:
      - {type: sphere, center: [0, 0, 0], radius: 0.05, name: elbow}
      - {type: capsule, p0: [0, 0, -0.03], p1: [0, 0, -0.21], radius: 0.042, name: forearm}
  r_forearm:
    coarse: {type: capsule, p0: [0, 0, 0], p1: [0, 0, -0.21], radius: 0.05}
    fine:
      - {type: sphere, center: [0, 0, 0], radius: 0.05, name: elbow}
      - {type: capsule, p0: [0, 0, -0.03], p1: [0, 0, -0.21], radius: 0.042, name: forearm}
  l_hand:
    coarse: {type: capsule, p0: [0, 0, 0.06], p1: [0, 0, -0.04], radius: 0.05}
    fine:
      - {type: capsule, p0: [0, 0, 0.05], p1: [0, 0, -0.01], radius: 0.04, name: palm}
      - {type: capsule, p0: [0, 0, -0.01], p1: [0, 0, -0.05], radius: 0.03, name: fingers}
  r_hand:
    coarse: {type: capsule, p0: [0, 0, 0.06], p1: [0, 0, -0.04], radius: 0.05}
    fine:
      - {type: capsule, p0: [0, 0, 0.05], p1: [0, 0, -0.01], radius: 0.04, name: palm}
      - {type: capsule, p0: [0, 0, -0.01], p1: [0, 0, -0.05], radius: 0.03, name: fingers}
# Pairs never checked besides the adjacent ones: segments that touch by
# construction at a joint whose range keeps them apart (torso-head through the
# neck links, torso-upper arm through the shoulder links, torso-thigh across
# the pelvis), and the legs against each other (the walking controller owns them).
exclude_pairs:
  - [torso, head]
  - [torso, l_upper_arm]
  - [torso, r_upper_arm]
  - [torso, l_thigh]
  - [torso, r_thigh]
  - [l_thigh, r_thigh]
  - [l_thigh, r_shin]
  - [l_thigh, r_foot]
  - [l_shin, r_thigh]
  - [l_shin, r_shin]
  - [l_shin, r_foot]
  - [l_foot, r_thigh]
  - [l_foot, r_shin]
  - [l_foot, r_foot]
