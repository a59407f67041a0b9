# Hand-written outside the sampler's shapes (multi-task policy holdout).
name: hw09_repeated_visit
map: supermarket
agents:
  r1:
    start: dock
root: t
nodes:
  t: F(grocery_r1 & F(packing_r1 & F(grocery_r1 & F packing_r1)))
