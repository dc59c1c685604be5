# Generated obstacles with a target stream (docs/method.md, "Obstacles" and
# "Interactive targets"; docs/results.md, "Obstacles"): 100 episodes of
# 12 s, each with 3 objects (spheres and capsules, 3-6 cm) that cross the
# workspace in front of the robot at 0.3-0.5 m/s at random times, done by
# 70 % of the episode (8.4 s), while every hand gets a new random
# collision-free target every 0.5-2 s up to 6 s; the last targets are held
# from then on and count as reached at the end of the episode, after every
# object has passed.
#   sca batch models/asimo/obstacles-interactive-100.yaml --out out/obstacles-interactive-100
robot: .
controller: nullspace-task-interval
backend: ssl
dt: 0.005
duration: 12.0
reach_tolerance: 0.001
random: {n: 100, seed: 2026, clearance: 0.05, retarget_every: [0.5, 2.0], retarget_until: 6.0}
random_obstacles: {n_per_episode: 3, speed: [0.3, 0.5], radius: [0.03, 0.06], kind: mixed, seed: 7}
