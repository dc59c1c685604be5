# The paper's random test as a target stream: 100 episodes of 8 s; every
# effector gets a new random collision-free target every 0.5-2 s while the
# robot is still moving (docs/method.md, "Interactive targets").
robot: .
duration: 8.0
random: {n: 100, seed: 2007, clearance: 0.05, retarget_every: [0.5, 2.0]}
