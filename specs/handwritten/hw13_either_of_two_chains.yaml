# Hand-written outside the sampler's shapes (multi-task policy holdout).
name: hw13_either_of_two_chains
map: supermarket
agents:
  r2:
    start: dock
  r3:
    start: dock
root: t
nodes:
  t: F(pet_r2 & F packing_r2) | F(pet_r3 & F packing_r3)
