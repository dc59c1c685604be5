# Generated obstacles (docs/method.md, "Obstacles"; docs/results.md,
# "Obstacles"): 100 episodes of the paper's random targets for both hands
# (clearance = the yellow zone), each with 3 objects (spheres and capsules,
# 3-6 cm) that cross the workspace in front of the robot at 0.3-0.5 m/s,
# at random times, done by 70 % of the 12 s episode. Targets count as
# reached at the end of the episode, after every object has passed.
#   sca batch models/asimo/obstacles-100.yaml --out out/obstacles-100
robot: .
controller: nullspace-task-interval
backend: ssl
dt: 0.005
duration: 12.0
reach_tolerance: 0.001
random: {n: 100, seed: 2026, clearance: 0.05}
random_obstacles: {n_per_episode: 3, speed: [0.3, 0.5], radius: [0.03, 0.06], kind: mixed, seed: 7}
