# Hand-written outside the sampler's shapes (multi-task policy holdout).
name: hw02_chain4_one_node
map: supermarket
agents:
  r2:
    start: dock
root: t
nodes:
  t: F(pet_r2 & F(electronics_r2 & F(packing_r2 & F dock_r2)))
