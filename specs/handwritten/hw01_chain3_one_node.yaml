# Hand-written outside the sampler's shapes (multi-task policy holdout).
name: hw01_chain3_one_node
map: supermarket
agents:
  r1:
    start: dock
root: t
nodes:
  t: F(grocery_r1 & F(health_r1 & F packing_r1))
