# The paper's random test (section V): 100 episodes, each with targets for both
# hands taken from a random joint configuration within the limits whose
# minimum distance is above the yellow zone (runner::randomEpisodes), run
# with the paper's controller.
#   sca batch models/asimo/random-100.yaml --out out/random-100
description: 100 random targets for both arms, the paper's controller
robot: .
controller: nullspace-task-interval
backend: ssl
dt: 0.005
duration: 6.0
reach_tolerance: 0.001
params: {warning_zone: 0.10, yellow_zone: 0.05, red_zone: 0.003}
random: {n: 3, seed: 2007, clearance: 0.05}
