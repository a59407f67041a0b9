# Hand-written outside the sampler's shapes (multi-task policy holdout).
name: hw15_avoid_until_across_leaves
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t
nodes:
  t: F t1 & F t2
  t1: '!electronics_r1 U furniture_r2'
  t2: F(electronics_r1 & F packing_r1)
