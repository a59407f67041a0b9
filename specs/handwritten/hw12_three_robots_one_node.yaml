# Hand-written outside the sampler's shapes (multi-task policy holdout).
name: hw12_three_robots_one_node
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
  r3:
    start: dock
root: t
nodes:
  t: F grocery_r1 & F health_r2 & F outdoor_r3
