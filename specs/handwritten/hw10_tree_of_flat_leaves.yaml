# Hand-written outside the sampler's shapes (multi-task policy holdout).
name: hw10_tree_of_flat_leaves
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t
nodes:
  t: F t1 & F t2
  t1: F(grocery_r1 & F(health_r1 & F packing_r1))
  t2: F outdoor_r2 & F pet_r2
