# A parameter study (`sca sweep models/asimo/sweep-zones.yaml --out DIR`):
# the yellow zone and the spring constant of eq. 6, for the paper's controller
# and the gradient baseline, on the paper's random test (100 episodes).
description: yellow zone x spring constant, two controllers, 100 random targets
robots: [.]
controllers: [nullspace-task-interval, gradient-nullspace]
grid:
  yellow_zone: [0.03, 0.04, 0.05, 0.06]
  k: [10, 20]
sets:
  - {random: 100, seeds: [2007]}
