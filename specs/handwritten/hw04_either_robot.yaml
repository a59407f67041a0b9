# Hand-written outside the sampler's shapes (multi-task policy holdout).
name: hw04_either_robot
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t
nodes:
  t: F health_r1 | F health_r2
