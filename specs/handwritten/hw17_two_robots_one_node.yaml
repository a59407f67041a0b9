# Hand-written outside the sampler's shapes (multi-task policy holdout).
name: hw17_two_robots_one_node
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t
nodes:
  t: F(outdoor_r1 & F outdoor_r2) & F packing_r1
